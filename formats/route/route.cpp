#include "formats/route/route.hpp"

namespace swath {

const char* to_string(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::swath: return "swath";
    case SegmentKind::link: return "link";
    case SegmentKind::headland: return "headland";
    case SegmentKind::transit: return "transit";
  }
  return "unknown";
}

}  // namespace swath
