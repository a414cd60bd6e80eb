// index.html: the report page. One file that works from file:// with no server and no network:
// the page's style sheet and script (validate/report/, embedded at build time) are inline, the
// images are the relative files beside it, and the data is report.json's own text in a
// <script type="application/json"> element. The script renders everything from that data, as
// text and attributes only; so the page has one schema, report.json's (docs/report.md). The
// same Report gives the same bytes.

#include "validate/generated/report_page.h"
#include "validate/report.h"
#include "validate/report_text.h"

namespace stencilref::validate {

std::string reportHtml(const Report& report) {
    return detail::kPageHead + detail::scriptSafeJson(reportJson(report)) + detail::kPageTail;
}

}  // namespace stencilref::validate
