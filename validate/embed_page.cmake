# cmake -DOUTPUT=<header> -DPAGE=<index.html> -DCSS=<report.css> -DJS=<report.js> -P embed_page.cmake
#
# Writes a C++ header that holds the report page (validate/report/) as two raw string literals:
# index.html with report.css and report.js put in place of its `@@REPORT_CSS@@` and
# `@@REPORT_JS@@` markers, split at its `@@REPORT_DATA@@` marker, where report_html.cpp puts the
# report's JSON. So the page is edited as ordinary files and is still part of the library (no
# file to find at run time).
if(NOT OUTPUT OR NOT PAGE OR NOT CSS OR NOT JS)
    message(FATAL_ERROR "usage: cmake -DOUTPUT=<header> -DPAGE=<html> -DCSS=<css> -DJS=<js> "
                        "-P embed_page.cmake")
endif()

file(READ "${PAGE}" page)
file(READ "${CSS}" css)
file(READ "${JS}" js)
foreach(marker IN ITEMS REPORT_CSS REPORT_JS REPORT_DATA)
    string(FIND "${page}" "@@${marker}@@" at)
    if(at EQUAL -1)
        message(FATAL_ERROR "${PAGE} has no @@${marker}@@ marker")
    endif()
endforeach()
foreach(source IN ITEMS page css js)
    if(${source} MATCHES "\\)page\"")
        message(FATAL_ERROR "the report page's ${source} contains )page\", the end of the raw "
                            "string literal")
    endif()
endforeach()
# Inline, the style sheet and the script must not end their own element.
if(css MATCHES "</style")
    message(FATAL_ERROR "${CSS} contains </style, which would end its <style> element")
endif()
if(js MATCHES "</script")
    message(FATAL_ERROR "${JS} contains </script, which would end its <script> element")
endif()
string(REPLACE "@@REPORT_CSS@@" "${css}" page "${page}")
string(REPLACE "@@REPORT_JS@@" "${js}" page "${page}")
string(FIND "${page}" "@@REPORT_DATA@@" at)
string(SUBSTRING "${page}" 0 ${at} head)
math(EXPR tail_at "${at} + 15")
string(SUBSTRING "${page}" ${tail_at} -1 tail)

set(text "// Generated from validate/report/ by validate/embed_page.cmake: do not edit.\n")
string(APPEND text "#pragma once\n\nnamespace stencilref::validate::detail {\n\n")
string(APPEND text "/// index.html up to the report's JSON (report.css inline).\n")
string(APPEND text "inline constexpr const char* kPageHead = R\"page(${head})page\";\n\n")
string(APPEND text "/// index.html after the report's JSON (report.js inline).\n")
string(APPEND text "inline constexpr const char* kPageTail = R\"page(${tail})page\";\n\n")
string(APPEND text "}  // namespace stencilref::validate::detail\n")

# Rewritten only when it changes, so that an unchanged page recompiles nothing.
file(WRITE "${OUTPUT}.tmp" "${text}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
