#include "firmware_bridge/fault_injection.hpp"

namespace swath::fw {

double FaultInjectingTransport::uniform() {
  // splitmix64: tiny, seedable, the same sequence everywhere.
  std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

FaultInjectingTransport::Fate FaultInjectingTransport::decide() {
  if (cfg_.silence) {
    ++fstats_.silenced;
    return Fate::drop;
  }
  const double u = uniform();
  if (u < cfg_.drop_fraction) {
    ++fstats_.dropped;
    return Fate::drop;
  }
  if (u < cfg_.drop_fraction + cfg_.corrupt_fraction) {
    ++fstats_.corrupted;
    return Fate::corrupt;
  }
  return Fate::pass;
}

void FaultInjectingTransport::corrupt(can_frame& f) {
  if (f.len == 0) return;
  const auto bit = static_cast<unsigned>(uniform() * f.len * 8) % (f.len * 8u);
  f.data[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
}

SendResult FaultInjectingTransport::send(const can_frame& frame, std::int64_t deadline_us) {
  if (!cfg_.on_send) return inner_.send(frame, deadline_us);
  switch (decide()) {
    case Fate::drop: return SendResult::sent;
    case Fate::corrupt: {
      can_frame f = frame;
      corrupt(f);
      return inner_.send(f, deadline_us);
    }
    case Fate::pass: break;
  }
  return inner_.send(frame, deadline_us);
}

RecvResult FaultInjectingTransport::receive(RxFrame& out, int timeout_us) {
  for (;;) {
    const RecvResult r = inner_.receive(out, timeout_us);
    if (r != RecvResult::frame || !cfg_.on_receive) return r;
    const Fate fate = decide();
    if (fate == Fate::pass) return r;
    if (fate == Fate::corrupt) {
      corrupt(out.frame);
      return r;
    }
    // Dropped: look for the next frame without waiting again.
    timeout_us = 0;
  }
}

}  // namespace swath::fw
