// A PlanRequest as it comes off the wire: Cyclone's sertype decodes the bytes (from_ser, then
// to_sample), then plannerd's check of every field turns the sample into a query or a status.
#include "cyclone_sertype.hpp"
#include "fivebar/model/robot_model.hpp"
#include "fivebar/wire/plan.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ddsi_sertype* const type =
      fivebar::fuzz::cyclone_sertype<fivebar_PlanRequest>("fuzz/plan_request");
  static const fivebar::model::RobotModel robot = fivebar::model::dextar();
  fivebar::dds::Sample<fivebar_PlanRequest> request;
  if (!fivebar::fuzz::decode_like_a_reader(type, fivebar::fuzz::bytes_of(data, size), request))
    return 0;
  static_cast<void>(fivebar::wire::query_from_request(*request, robot));
  static_cast<void>(fivebar::wire::query_from_request(*request, robot, {},
                                                      fivebar::kinematics::Joints(1.0, 2.0)));
  return 0;
}
