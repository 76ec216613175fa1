#pragma once
// Gait phases for scheduled impedance (the paper's Section V: "scheduling of the impedance
// parameters by walking phase"). A phase is known either from the reference clock (a fraction
// of the stride) or from the simulated contact of the heel and toe.
#include <string>
#include <vector>

namespace rpbc::control {

enum class PhaseSource { GaitFraction, ContactEvents };

// The four phases of the contact-event detector, in this order.
inline const std::vector<std::string>& contact_event_phase_names() {
  static const std::vector<std::string> names{"loading_response", "stance", "pre_swing", "swing"};
  return names;
}

struct PhaseModel {
  PhaseSource source = PhaseSource::GaitFraction;
  std::vector<std::string> names;  // one per phase
  // GaitFraction: phase p starts at stride fraction boundaries[p] (strictly increasing, in
  // [0, 1)); the last phase wraps around to boundaries[0] of the next stride. Fraction 0 is
  // t = 0 of the reference (heel contact in the gait data).
  std::vector<double> boundaries;
  double period_s = 1.0;  // stride period of the reference clock
  // ContactEvents: slots into Environment::points of the heel and the toe. The phase follows
  // the contact set: heel only → loading_response, heel and toe → stance, toe only →
  // pre_swing, neither → swing; heel strike, foot flat, heel off and toe off are its edges.
  int heel_slot = -1, toe_slot = -1;

  int size() const { return static_cast<int>(names.size()); }
};

// Phase index of the contact-event detector for a contact set.
inline int contact_event_phase(bool heel_in_contact, bool toe_in_contact) {
  if (heel_in_contact) return toe_in_contact ? 1 : 0;
  return toe_in_contact ? 2 : 3;
}

}  // namespace rpbc::control
