// The network the weights fuzz target decodes into (and its corpus is made
// for): small, so a fuzz iteration is cheap.
#pragma once

#include "coordinator/nn/discriminator_net.hpp"

namespace privflock::fuzz {

inline nn::DiscriminatorShape small_shape() {
  nn::DiscriminatorShape s;
  s.robots = 3;
  s.samples = 3;
  s.channels = 2;
  s.hidden = 4;
  return s;
}

}  // namespace privflock::fuzz
