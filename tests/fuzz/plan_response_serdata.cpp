// A PlanResponse as it comes off the wire into our own serdata (fivebar/dds/fast_serdata.hpp with
// the codec of libs/dds/src/plan_response_type.cpp, every client's reply reader), checked against
// Cyclone's generic CDR as the independent method: both accept the same bytes and decode them to
// the same sample. Key-only messages (the end of an instance) go through the same bytes as SDK_KEY.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cyclone_sertype.hpp"
#include "fivebar/contract/plan_response_type.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fuzz_support.hpp"

namespace {

using fivebar::dds::Sample;
using Response = fivebar_PlanResponse;

[[noreturn]] void disagree(const char* what) {
  std::fprintf(stderr, "plan_response_serdata: %s\n", what);
  std::abort();
}

ddsi_serdata* from_bytes(const ddsi_sertype* type, ddsi_serdata_kind kind,
                         std::span<const std::byte> bytes) {
  ddsrt_iovec_t iov{const_cast<std::byte*>(bytes.data()),
                    static_cast<ddsrt_iov_len_t>(bytes.size())};
  return ddsi_serdata_from_ser_iov(type, kind, 1, &iov, bytes.size());
}

/// What every reader and the instance bookkeeping do with a serdata besides to_sample.
void use(const ddsi_serdata* d) {
  std::vector<std::byte> bytes(ddsi_serdata_size(d));
  ddsi_serdata_to_ser(d, 0, bytes.size(), bytes.data());
  char text[256];
  static_cast<void>(ddsi_serdata_print(d, text, sizeof text));
  ddsi_keyhash keyhash{};
  ddsi_serdata_get_keyhash(d, &keyhash, false);
  ddsi_serdata* untyped = ddsi_serdata_to_untyped(d);
  if (untyped == nullptr) disagree("no untyped serdata of an accepted one");
  Sample<Response> key;
  if (!ddsi_serdata_untyped_to_sample(d->type, untyped, key.get(), nullptr, nullptr)) {
    disagree("untyped_to_sample refused its own key");
  }
  ddsi_serdata_unref(untyped);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static ddsi_sertype* const type = fivebar::contract::new_plan_response_sertype();
  const auto bytes = fivebar::fuzz::bytes_of(data, size);

  Sample<Response> theirs;
  const bool cyclone = fivebar::dds::deserialize(bytes, theirs);
  ddsi_serdata* d = from_bytes(type, SDK_DATA, bytes);
  if ((d != nullptr) != cyclone)
    disagree(cyclone ? "refused bytes Cyclone accepts" : "accepted bytes Cyclone refuses");
  if (d != nullptr) {
    Sample<Response> ours;
    if (!ddsi_serdata_to_sample(d, ours.get(), nullptr, nullptr))
      disagree("to_sample failed on accepted bytes");
    if (fivebar::dds::serialize(*ours) != fivebar::dds::serialize(*theirs))
      disagree("decoded another sample");
    use(d);
    ddsi_serdata_unref(d);
  }
  if (ddsi_serdata* key = from_bytes(type, SDK_KEY, bytes); key != nullptr) {
    Sample<Response> sample;
    static_cast<void>(ddsi_serdata_to_sample(key, sample.get(), nullptr, nullptr));
    use(key);
    ddsi_serdata_unref(key);
  }
  return 0;
}
