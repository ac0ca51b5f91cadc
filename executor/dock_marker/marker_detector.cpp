#include "executor/dock_marker/marker_detector.hpp"

#include <atomic>

namespace swath::exec {

namespace {
std::atomic<MarkerDetectorFactory> g_factory{nullptr};
}

void set_marker_detector_factory(MarkerDetectorFactory factory) { g_factory.store(factory); }
MarkerDetectorFactory marker_detector_factory() { return g_factory.load(); }

}  // namespace swath::exec
