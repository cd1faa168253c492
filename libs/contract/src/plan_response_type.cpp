#include "fivebar/contract/plan_response_type.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstring>

#include "fivebar/dds/fast_serdata.hpp"
#include "fivebar/dds/sample.hpp"
#include "fivebar/plan.h"

namespace fivebar::contract {
namespace {

namespace cdr = dds::cdr;
using dds::FixedSequence;
using dds::put_fixed_sequence;
using dds::view;
using Response = fivebar_PlanResponse;
using Point = fivebar_TrajectoryPoint;
static_assert(sizeof(Point) == 9 * sizeof(double), "a TrajectoryPoint is 9 doubles, unpadded");

// Highest values of the contract's enums (idl/fivebar/plan.idl): Cyclone rejects larger ones.
constexpr std::uint32_t kMaxStatus = fivebar_PLAN_BUSY;
constexpr std::uint32_t kMaxMethod = fivebar_METHOD_CARTESIAN_PATH;
constexpr std::uint32_t kMaxMode = fivebar_WM_PLUS_PLUS;

template <std::size_t N>
bool terminated(const char (&field)[N]) noexcept {
  return std::memchr(field, '\0', N) != nullptr;
}

template <class E>
bool get_enum(cdr::Reader& in, E& field, std::uint32_t max) noexcept {
  std::uint32_t value = 0;
  if (!in.get(value) || value > max) return false;
  field = static_cast<E>(value);
  return true;
}

/// The codec of the fast serdata (fast_serdata.hpp) for fivebar::PlanResponse.
struct PlanResponseCodec {
  using Sample = Response;
  struct Key {
    std::uint64_t request_id;
    char client_id[(sizeof Response::client_id + 7) / 8 * 8];  ///< zero-filled after the text
  };
  static constexpr const dds_topic_descriptor_t* descriptor = &fivebar_PlanResponse_desc;
  // its length, the text with its NUL, padding to 8, request_id
  static constexpr std::size_t kMaxKeySize =
      sizeof(std::uint32_t) + sizeof Response::client_id + 7 + sizeof(std::uint64_t);

  static bool key_of(const Response& r, Key& key) noexcept {
    if (!terminated(r.client_id)) return false;
    std::memcpy(key.client_id, r.client_id, std::strlen(r.client_id));  // zeros after it
    key.request_id = r.request_id;
    return true;
  }
  /// What Cyclone's writer refuses too: strings without their NUL, enums out of range.
  static bool writable(const Response& r) noexcept {
    return terminated(r.client_id) && terminated(r.message) && terminated(r.planner_id) &&
           static_cast<std::uint32_t>(r.status) <= kMaxStatus &&
           static_cast<std::uint32_t>(r.method) <= kMaxMethod &&
           static_cast<std::uint32_t>(r.start_mode) <= kMaxMode &&
           static_cast<std::uint32_t>(r.goal_mode) <= kMaxMode &&
           (r.points._length == 0 || r.points._buffer != nullptr);
  }
  /// The members in the IDL's order, as Cyclone writes them.
  static void write(const Response& r, cdr::Writer& out) noexcept {
    out.put_string(view(r.client_id));
    out.put(r.request_id);
    out.put(static_cast<std::uint32_t>(r.status));
    out.put_string(view(r.message));
    out.put_string(view(r.planner_id));
    out.put(static_cast<std::uint32_t>(r.method));
    out.put(static_cast<std::uint32_t>(r.start_mode));
    out.put(static_cast<std::uint32_t>(r.goal_mode));
    out.put(r.duration);
    out.put(r.planning_time);
    out.put(r.environment_version);
    put_fixed_sequence(out, r.points);
  }
  static bool read(cdr::Reader& in, Response* out) noexcept {
    Response head{};
    FixedSequence<Point> points;
    if (!in.get_string(head.client_id) || !in.get(head.request_id) ||
        !get_enum(in, head.status, kMaxStatus) || !in.get_string(head.message) ||
        !in.get_string(head.planner_id) || !get_enum(in, head.method, kMaxMethod) ||
        !get_enum(in, head.start_mode, kMaxMode) || !get_enum(in, head.goal_mode, kMaxMode) ||
        !in.get(head.duration) || !in.get(head.planning_time) ||
        !in.get(head.environment_version) || !points.read(in)) {
      return false;
    }
    if (out == nullptr) return true;
    head.points = out->points;
    if (!points.copy_to(head.points)) return false;
    *out = head;
    return true;
  }
  static void write_key(const Key& key, cdr::Writer& out) noexcept {
    out.put_string(view(key.client_id));
    out.put(key.request_id);
  }
  /// Into a zero-filled key.
  static bool read_key(cdr::Reader& in, Key& key) noexcept {
    char client_id[sizeof Response::client_id];  // at most as long as a sample's
    if (!in.get_string(client_id) || !in.get(key.request_id)) return false;
    std::memcpy(key.client_id, client_id, sizeof client_id);
    return true;
  }
  static void set_key(const Key& key, Response& r) noexcept {
    std::memcpy(r.client_id, key.client_id, sizeof r.client_id);
    r.request_id = key.request_id;
  }
  /// The text up to its NUL and the id: hashing the zeros after the text cost some 30 ns a reply.
  static std::uint32_t hash(const Key& key, std::uint32_t basehash) noexcept {
    const std::uint32_t text = ddsrt_mh3(key.client_id, std::strlen(key.client_id), basehash);
    return ddsrt_mh3(&key.request_id, sizeof key.request_id, text);
  }
  static int print_key(const Key& key, char* buffer, std::size_t size) noexcept {
    return std::snprintf(buffer, size, "{client_id=\"%s\",request_id=%" PRIu64 "}", key.client_id,
                         key.request_id);
  }
};

}  // namespace

ddsi_sertype* new_plan_response_sertype() noexcept {
  return dds::new_fast_sertype<PlanResponseCodec>();
}

dds_entity_t create_plan_response_topic(dds_entity_t participant, const char* name) noexcept {
  return dds::create_fast_topic<PlanResponseCodec>(participant, name);
}

}  // namespace fivebar::contract
