// io::XmlEscape: the markup characters become entities, everything else stays.
#include "common/io/xml_escape.h"

#include <catch2/catch.hpp>

namespace ubsrl::io {
namespace {

TEST_CASE("XmlEscape replaces the five markup characters and keeps the rest", "[io]") {
  CHECK(XmlEscape("") == "");
  CHECK(XmlEscape("ubsrl, seed 1 (300k)") == "ubsrl, seed 1 (300k)");
  CHECK(XmlEscape("a<b>&\"c\"'d'") == "a&lt;b&gt;&amp;&quot;c&quot;&apos;d&apos;");
  // An entity already in the text is escaped again: the text is shown as typed.
  CHECK(XmlEscape("&amp;") == "&amp;amp;");
  CHECK(XmlEscape("λ₁ ≤ 100") == "λ₁ ≤ 100");
}

}  // namespace
}  // namespace ubsrl::io
