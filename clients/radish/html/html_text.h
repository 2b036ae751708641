// Text for the self-contained HTML pages the CLI writes (`radish query
// --html`, `radish eval --html`): escaping and data: URIs, so a page carries
// its images inline and opens anywhere, with no files beside it.
#ifndef RADISH_CLIENTS_RADISH_HTML_HTML_TEXT_H_
#define RADISH_CLIENTS_RADISH_HTML_HTML_TEXT_H_

#include <string>
#include <string_view>

namespace radish::cli {

// `text` safe inside an element or a quoted attribute: & < > " ' escaped.
std::string HtmlEscape(std::string_view text);

// RFC 4648 base64 with padding, no line breaks.
std::string Base64Encode(std::string_view bytes);

// "data:image/png;base64,..." for an <img src>.
std::string PngDataUri(std::string_view png_bytes);

// "data:image/svg+xml;base64,..." for an <img src>.
std::string SvgDataUri(std::string_view svg_text);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_HTML_HTML_TEXT_H_
