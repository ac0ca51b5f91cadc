// libFuzzer target: any text gives a SiteConfig or an error naming the file, never a crash.
#include <cstdlib>
#include <string_view>

#include "formats/site/site.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto s = swath::parse_site(text, SWATH_FUZZ_SITE_DIR, "fuzz.toml");
  if (!s.ok() && s.error().rfind("fuzz.toml", 0) != 0) std::abort();
  return 0;
}
