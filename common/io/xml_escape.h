// Text for XML (the SVG pictures of `ubsrl sim --render` and `ubsrl plot`): the five
// characters with a meaning in markup replaced by their entities, so that a run label or a
// title can be any text.
#ifndef UBSRL_COMMON_IO_XML_ESCAPE_H_
#define UBSRL_COMMON_IO_XML_ESCAPE_H_

#include <string>
#include <string_view>

namespace ubsrl::io {

// & < > " ' as &amp; &lt; &gt; &quot; &apos;, the rest unchanged (valid in element text and
// in attribute values of either quote).
std::string XmlEscape(std::string_view text);

}  // namespace ubsrl::io

#endif  // UBSRL_COMMON_IO_XML_ESCAPE_H_
