#pragma once
// The hip-height offset of the gait reference (model card "Reference gait"): q1_d = h − mean(h)
// + o, with o solved so that over the stride the deepest contact point, moved along the
// reference, penetrates the belt by the preload δ.
#include <string>
#include <vector>

#include "contact/belt.hpp"
#include "model/chain.hpp"
#include "reference/trajectory.hpp"

namespace rpbc::spec {

// Bisection on o; throws UserError (file, pointer) when no offset reaches the preload (the
// joint does not lift the contact points, or there are none).
double solve_preload_offset(const model::Model& model, const contact::Environment& env,
                            const reference::Reference& reference, int joint, double preload_m,
                            double period_s, const std::string& file, const std::string& pointer);

// Warnings for a reference that walks outside the usable preload window: a point starting
// inside the belt, a point penetrating in mid-swing (scuffing), a point never loaded in stance.
// `preload_solved`: a joint's offset was solved from a preload (the hint blames the preload),
// else the hint names the missing "preload_m".
std::vector<std::string> reference_contact_warnings(const model::Model& model,
                                                    const contact::Environment& env,
                                                    const reference::Reference& reference,
                                                    double period_s, double stance_fraction,
                                                    bool preload_solved);

}  // namespace rpbc::spec
