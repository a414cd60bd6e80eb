#include "validate/report.h"
namespace stencilref::validate {
void writeReport(const Report&, const std::filesystem::path&) {}
std::string reportJson(const Report&) { return "{}"; }
Report readReportJson(const std::filesystem::path&) { return {}; }
Report mergeReports(const std::vector<Report>& s) { return s.at(0); }
}  // namespace stencilref::validate
