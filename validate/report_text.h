#pragma once
/// Text helpers shared by the report writers (validate/report_*.cpp): escaping for XML,
/// Markdown and JSON embedded in a script, and the order the rows are shown in.

#include <string>
#include <string_view>
#include <vector>

#include "validate/report.h"

namespace stencilref::validate::detail {

/// `text` with every invalid UTF-8 sequence replaced by U+FFFD.
std::string validUtf8(std::string_view text);
/// Escapes `& < > " '` for XML 1.0 text and attributes; control characters that XML 1.0 cannot
/// hold become U+FFFD; in attributes, newlines and tabs become character references.
std::string xmlEscape(std::string_view text, bool attribute = false);
/// A Markdown table cell: `\ | < > & [` escaped, newlines as `<br>`, other control characters
/// as `\xNN`, bare URLs and addresses kept from becoming links.
std::string markdownCell(std::string_view text);
/// JSON text safe inside <script>: `< > &` and U+2028/U+2029 as \u escapes.
std::string scriptSafeJson(std::string_view json);

/// Row indices in display order: errors, then failures, then passes; stable otherwise.
std::vector<std::size_t> displayOrder(const std::vector<Row>& rows);
/// The row's classes with pixels as "mirror_leak 1234, double_blend 56" (in class order); the
/// verdict when there are none; "error: MESSAGE" for an error row.
std::string foundClasses(const Row& row);
/// Seconds as "1.23 s" (or "1 min 02 s" from a minute on).
std::string formatSeconds(double seconds);

}  // namespace stencilref::validate::detail
