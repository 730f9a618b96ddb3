// Text written into XML or HTML: the characters with a meaning in markup (& < > " ') as
// references, and tab, line feed and carriage return as character references, so that the
// same text is safe in element content and inside a quoted attribute (where a reader would
// otherwise turn those three into spaces). Every other byte, UTF-8 included, is kept.
#pragma once

#include <string>
#include <string_view>

namespace tvsim::xml {

std::string escape(std::string_view s);

}  // namespace tvsim::xml
