#pragma once
// Internal to hal_llt_scanner: the concrete sources behind make_profile_source().
#include <memory>

#include "hal/llt_scanner/profile_source.h"

namespace pelletcell::scanner {

std::unique_ptr<ProfileSource> make_sim_profile_source();
std::unique_ptr<ProfileSource> make_replay_profile_source();

}  // namespace pelletcell::scanner
