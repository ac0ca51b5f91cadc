// Text fields the office writes and the robot prints (site names): valid UTF-8 without
// control characters, so a name can neither break a one-line message or log record nor
// move a terminal's cursor.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace swath {

// Empty when `text` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing
// beyond U+10FFFF) without control characters (Unicode category Cc: U+0000-U+001F,
// U+007F-U+009F); otherwise what is wrong and at which byte, e.g. "control character U+0007
// at byte 4" or "invalid UTF-8 at byte 2".
std::optional<std::string> text_problem(std::string_view text);

// `text` safe to quote in a one-line message: printable ASCII as it is, every other byte as
// \xNN (so a refused name can be shown without acting on the terminal).
std::string escaped_text(std::string_view text);

}  // namespace swath
