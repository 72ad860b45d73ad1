// What a demos file carries for robomimic's and LIBERO's own loaders beyond the demos themselves
// (docs/formats.md), and the conventions of files those projects publish that g2p reads. Include
// only from .cc files: it brings in <hdf5.h>.
#pragma once

#include <string>

#include "core/data/io/demos.h"
#include "core/data/io/hdf5_util.h"

namespace g2p::demos_layout {

// data/demo_<i>/next_obs/KEY: observation t + 1 at row t, the last row repeating the last
// observation (a recording ends at its last action and holds no observation after it).
void WriteNextObs(const h5::Location& loc, const std::string& base, const Demo& d);
// data/demo_<i>/obs/ee_states (T,6): LIBERO's end-effector state, position then axis-angle.
void WriteEeStates(const h5::Location& loc, const std::string& base, const Demo& d);

// data.attrs beyond env_args: total, g2p_format and tag, macros_image_convention, num_demos, env_name
// and problem_info (from env_args' task and prompt), and mask/train, mask/valid: a split of the
// demos' names, seeded by env_args' seed, valid_fraction of them (at least one when there are
// two or more) in mask/valid.
void WriteFileMetadata(const h5::Location& loc, const std::string& env_args, int64_t demos, int64_t total,
                       const DemosOptions& options);

// The image convention a file declares (macros_image_convention; robosuite's "opengl" stores
// rows bottom-up) and a demo's frames turned to g2p's ("opencv": the top row first).
std::string ImageConventionOf(const h5::Location& loc);
void ToTopRowFirst(Demo& d);

}  // namespace g2p::demos_layout
