// Translators between LCM messages and the toolkit's Eigen types. They own no sockets. A message
// that does not fit (wrong arm index, unknown marker names, non-finite numbers) is rejected with
// false, never half-applied: LCM has no authentication, receivers check what they get (FACTS §7).
#pragma once

#include <cstdint>

#include "control/balance_controller.h"
#include "drivers/arm_driver.h"
#include "model/force_plate.h"
#include "model/marker_set.h"
#include "slb_lcm/arm_command_t.hpp"
#include "slb_lcm/arm_status_t.hpp"
#include "slb_lcm/controller_status_t.hpp"
#include "slb_lcm/force_plate_t.hpp"
#include "slb_lcm/mocap_frame_t.hpp"

namespace slb::comm {

slb_lcm::mocap_frame_t ToMessage(const model::MarkerFrame& frame, const model::MarkerSet& set);
/// Fills `frame` (sized to `set`) by marker name; markers absent from the message are occluded.
/// False when the message holds a marker the set does not know or a visible non-finite position.
bool FromMessage(const slb_lcm::mocap_frame_t& msg, const model::MarkerSet& set, model::MarkerFrame* frame);

slb_lcm::arm_status_t ToMessage(int arm, std::int32_t frame_id, const drivers::ArmState& s, std::int8_t state);
bool FromMessage(const slb_lcm::arm_status_t& msg, int num_arms, drivers::ArmState* s);

slb_lcm::arm_command_t ToMessage(int arm, const drivers::ArmCommand& c, bool hold);
bool FromMessage(const slb_lcm::arm_command_t& msg, int num_arms, drivers::ArmCommand* c, bool* hold);

slb_lcm::force_plate_t ToMessage(std::int64_t utime, int plate, const model::PlateReading& r);
bool FromMessage(const slb_lcm::force_plate_t& msg, model::PlateReading* r);

slb_lcm::controller_status_t ToMessage(std::int64_t step, const control::ControllerStatus& s, int overruns);

}  // namespace slb::comm
