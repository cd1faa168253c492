// fivebar::PlanResponse with a serdata of our own (plan_response_type.hpp), checked against
// Cyclone's generic CDR of the same type as the independent method: the bytes it writes, the
// samples it reads in every encoding, the bytes it accepts and rejects, and, on domains (185,
// 184; loopback), data, key-only messages and key hashes exchanged with Cyclone's own sertype and
// replies written from two threads at once.
#include <gtest/gtest.h>

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_keyhash.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_support.hpp"
#include "fivebar/contract/plan_response_type.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/serialized.hpp"

namespace fivebar::dds {
namespace {

using Response = fivebar_PlanResponse;
constexpr dds_duration_t kWait = DDS_SECS(5);

/// Our sertype, unregistered, for calling the serdata operations directly.
struct OwnSertype {
  ddsi_sertype* type = contract::new_plan_response_sertype();
  OwnSertype() = default;
  OwnSertype(const OwnSertype&) = delete;
  OwnSertype& operator=(const OwnSertype&) = delete;
  ~OwnSertype() { ddsi_sertype_unref(type); }
};

/// One reference to a serdata (or none: null).
struct SerdataRef {
  ddsi_serdata* d;
  explicit SerdataRef(ddsi_serdata* serdata) : d(serdata) {}
  SerdataRef(const SerdataRef&) = delete;
  SerdataRef& operator=(const SerdataRef&) = delete;
  ~SerdataRef() {
    if (d != nullptr) ddsi_serdata_unref(d);
  }
};

std::vector<std::byte> bytes_of(const ddsi_serdata* d) {
  std::vector<std::byte> bytes(ddsi_serdata_size(d));
  ddsi_serdata_to_ser(d, 0, bytes.size(), bytes.data());
  return bytes;
}

ddsi_serdata* from_bytes(const ddsi_sertype* type, std::span<const std::byte> bytes,
                         ddsi_serdata_kind kind = SDK_DATA) {
  ddsrt_iovec_t iov{const_cast<std::byte*>(bytes.data()),
                    static_cast<ddsrt_iov_len_t>(bytes.size())};
  return ddsi_serdata_from_ser_iov(type, kind, 1, &iov, bytes.size());
}

/// Cyclone's generic CDR of a response, in either version and either byte order.
std::vector<std::byte> cyclone_bytes(const Response& r, Encoding encoding,
                                     bool big_endian = false) {
  if (!big_endian) return serialize(r, encoding);
  const bool xcdr2 = encoding == Encoding::Xcdr2;
  dds_ostream_t os;
  dds_ostream_init(&os, 0, xcdr2 ? CDR_ENC_VERSION_2 : CDR_ENC_VERSION_1);
  EXPECT_NE(dds_stream_write_with_byte_order(&os, reinterpret_cast<const char*>(&r),
                                             fivebar_PlanResponse_desc.m_ops, DDSRT_BOSEL_BE),
            nullptr);
  std::vector<std::byte> bytes(4 + os.m_index);
  bytes[1] = std::byte{static_cast<unsigned char>(xcdr2 ? 6 : 0)};
  std::memcpy(bytes.data() + 4, os.m_buffer, os.m_index);
  dds_ostream_fini(&os);
  return bytes;
}

std::string random_text(std::mt19937_64& rng, std::size_t max_size) {
  std::uniform_int_distribution<std::size_t> size(0, max_size);
  std::uniform_int_distribution<int> letter(' ', '~');
  std::string text(size(rng), ' ');
  for (char& c : text) c = static_cast<char>(letter(rng));
  return text;
}

double random_double(std::mt19937_64& rng) {
  switch (rng() % 8) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return -std::numeric_limits<double>::infinity();
    case 2:
      return -0.0;
    case 3:
      return std::numeric_limits<double>::denorm_min();
    default:
      return std::uniform_real_distribution<double>(-1e3, 1e3)(rng);
  }
}

Sample<Response> random_response(std::mt19937_64& rng, std::uint32_t max_points = 300) {
  Sample<Response> r;
  assign_string(r->client_id, random_text(rng, 64), "client_id");
  r->request_id = rng();
  r->status = static_cast<fivebar_PlanStatus>(rng() % (fivebar_PLAN_BUSY + 1));
  assign_string(r->message, random_text(rng, 512), "message");
  assign_string(r->planner_id, random_text(rng, 64), "planner_id");
  r->method = static_cast<fivebar_PlanMethod>(rng() % (fivebar_METHOD_CARTESIAN_PATH + 1));
  r->start_mode = static_cast<fivebar_WorkingMode>(rng() % (fivebar_WM_PLUS_PLUS + 1));
  r->goal_mode = static_cast<fivebar_WorkingMode>(rng() % (fivebar_WM_PLUS_PLUS + 1));
  r->duration = random_double(rng);
  r->planning_time = random_double(rng);
  r->environment_version = rng();
  resize(r->points, static_cast<std::uint32_t>(rng() % (max_points + 1)));
  for (fivebar_TrajectoryPoint& point : elements(r->points)) {
    auto* values = reinterpret_cast<double*>(&point);
    for (std::size_t i = 0; i < sizeof point / sizeof(double); ++i) values[i] = random_double(rng);
  }
  return r;
}

/// Field by field; doubles by their bits, so that NaNs compare.
void expect_same(const Response& a, const Response& b) {
  EXPECT_EQ(view(a.client_id), view(b.client_id));
  EXPECT_EQ(a.request_id, b.request_id);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(view(a.message), view(b.message));
  EXPECT_EQ(view(a.planner_id), view(b.planner_id));
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.start_mode, b.start_mode);
  EXPECT_EQ(a.goal_mode, b.goal_mode);
  EXPECT_EQ(std::memcmp(&a.duration, &b.duration, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.planning_time, &b.planning_time, sizeof(double)), 0);
  EXPECT_EQ(a.environment_version, b.environment_version);
  ASSERT_EQ(a.points._length, b.points._length);
  if (a.points._length > 0) {
    EXPECT_EQ(std::memcmp(a.points._buffer, b.points._buffer,
                          sizeof(fivebar_TrajectoryPoint) * a.points._length),
              0);
  }
}

TEST(PlanResponseType, WritesTheBytesCyclonesGenericCdrWrites) {
  OwnSertype own;
  std::mt19937_64 rng(20261213);
  for (int i = 0; i < 300; ++i) {
    const Sample<Response> r = random_response(rng);
    SerdataRef d(ddsi_serdata_from_sample(own.type, SDK_DATA, r.get()));
    ASSERT_NE(d.d, nullptr);
    ASSERT_EQ(bytes_of(d.d), cyclone_bytes(*r, Encoding::Xcdr1))
        << "sample " << i << ", " << r->points._length << " points";
  }
}

TEST(PlanResponseType, ReadsEveryEncodingCycloneWrites) {
  OwnSertype own;
  std::mt19937_64 rng(7);
  for (const Encoding encoding : {Encoding::Xcdr1, Encoding::Xcdr2}) {
    for (const bool big_endian : {false, true}) {
      for (int i = 0; i < 60; ++i) {
        const Sample<Response> sent = random_response(rng);
        const auto bytes = cyclone_bytes(*sent, encoding, big_endian);
        SerdataRef d(from_bytes(own.type, bytes));
        ASSERT_NE(d.d, nullptr) << "xcdr" << (encoding == Encoding::Xcdr2 ? 2 : 1)
                                << (big_endian ? " BE" : " LE");
        Sample<Response> fresh;
        ASSERT_TRUE(ddsi_serdata_to_sample(d.d, fresh.get(), nullptr, nullptr));
        expect_same(*sent, *fresh);
        EXPECT_EQ(bytes_of(d.d), bytes);  // forwarded as received (the logger's replay)
        // Into samples that already hold a response: a larger buffer is reused, a smaller one
        // grown.
        Sample<Response> holding = random_response(rng);
        ASSERT_TRUE(ddsi_serdata_to_sample(d.d, holding.get(), nullptr, nullptr));
        expect_same(*sent, *holding);
      }
    }
  }
  // XCDR2 may end in padding that its header counts (options, 2 low bits): not part of the data.
  const Sample<Response> sent = random_response(rng);
  auto padded = cyclone_bytes(*sent, Encoding::Xcdr2);
  padded.resize(padded.size() + 3, std::byte{0});
  padded[3] = std::byte{3};
  SerdataRef d(from_bytes(own.type, padded));
  ASSERT_NE(d.d, nullptr);
  Sample<Response> back;
  ASSERT_TRUE(ddsi_serdata_to_sample(d.d, back.get(), nullptr, nullptr));
  expect_same(*sent, *back);
  EXPECT_EQ(bytes_of(d.d), padded);
}

/// Cyclone's verdict on bytes: its own check and decoding (the one our logger's replay uses).
bool cyclone_accepts(std::span<const std::byte> bytes, Sample<Response>& out) {
  return deserialize(bytes, out);
}

TEST(PlanResponseType, AcceptsExactlyTheBytesCycloneAccepts) {
  OwnSertype own;
  std::mt19937_64 rng(99);
  int accepted = 0;
  int rejected = 0;
  for (int i = 0; i < 4000; ++i) {
    const Sample<Response> r = random_response(rng, 4);
    auto bytes = cyclone_bytes(*r, i % 4 == 3 ? Encoding::Xcdr2 : Encoding::Xcdr1, i % 2 == 1);
    switch (rng() % 4) {  // one damage: a byte, a length field's low byte, or the end
      case 0:
        bytes[4 + rng() % (bytes.size() - 4)] = std::byte(rng());
        break;
      case 1:
        bytes.resize(4 + rng() % (bytes.size() - 4));
        break;
      case 2:
        bytes[4 + (rng() % ((bytes.size() - 4) / 4)) * 4] ^= std::byte(1u << (rng() % 8));
        break;
      default:
        bytes.resize(bytes.size() + rng() % 16, std::byte(rng()));
        break;
    }
    Sample<Response> theirs;
    const bool cyclone = cyclone_accepts(bytes, theirs);
    SerdataRef d(from_bytes(own.type, bytes));
    ASSERT_EQ(d.d != nullptr, cyclone) << "case " << i << ", " << bytes.size() << " bytes";
    if (!cyclone) {
      ++rejected;
      continue;
    }
    ++accepted;
    Sample<Response> ours;
    ASSERT_TRUE(ddsi_serdata_to_sample(d.d, ours.get(), nullptr, nullptr));
    expect_same(*theirs, *ours);
  }
  EXPECT_GT(accepted, 400);  // both verdicts are well represented
  EXPECT_GT(rejected, 400);
}

// Found by tests/fuzz/plan_response_serdata: our serdata took an XCDR2 points sequence whose
// DHEADER counts more bytes than its points, which Cyclone refuses.
TEST(PlanResponseType, RefusesAnXcdr2PointsSequenceWhoseDheaderIsLargerThanItsPoints) {
  OwnSertype own;
  Sample<Response> r;
  assign_string(r->client_id, "client", "client_id");
  auto bytes = serialize(*r, Encoding::Xcdr2);  // ends with the DHEADER (4) and count 0 (4)
  const std::uint32_t larger = 8;
  std::memcpy(bytes.data() + bytes.size() - 8, &larger, sizeof larger);
  bytes.resize(bytes.size() + 4);  // the 4 bytes it claims
  Sample<Response> theirs;
  EXPECT_FALSE(cyclone_accepts(bytes, theirs));
  EXPECT_EQ(SerdataRef(from_bytes(own.type, bytes)).d, nullptr);
}

TEST(PlanResponseType, RejectsBadHeadersAndRefusesSamplesCycloneWouldNotWrite) {
  OwnSertype own;
  std::mt19937_64 rng(3);
  const Sample<Response> r = random_response(rng);
  auto bytes = cyclone_bytes(*r, Encoding::Xcdr1);
  for (const unsigned kind :
       {2u, 3u, 8u, 9u, 10u, 11u}) {  // PL_CDR, D_CDR2, PL_CDR2: not a final type's
    bytes[1] = std::byte(kind);
    EXPECT_EQ(SerdataRef(from_bytes(own.type, bytes)).d, nullptr) << kind;
  }
  EXPECT_EQ(SerdataRef(from_bytes(own.type, std::span(bytes).first(3))).d, nullptr);

  Sample<Response> unterminated = random_response(rng);
  std::memset(unterminated->message, 'x', sizeof unterminated->message);
  EXPECT_EQ(SerdataRef(ddsi_serdata_from_sample(own.type, SDK_DATA, unterminated.get())).d,
            nullptr);
  Sample<Response> bad_enum = random_response(rng);
  bad_enum->status = static_cast<fivebar_PlanStatus>(fivebar_PLAN_BUSY + 1);
  EXPECT_EQ(SerdataRef(ddsi_serdata_from_sample(own.type, SDK_DATA, bad_enum.get())).d, nullptr);
  // The key alone needs only a terminated client_id.
  EXPECT_NE(SerdataRef(ddsi_serdata_from_sample(own.type, SDK_KEY, bad_enum.get())).d, nullptr);
}

template <class Done>
bool eventually(Done done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

/// Takes one sample (data or an instance notice) from a reader of either sertype.
bool take_one(dds_entity_t reader, Sample<Response>& sample, dds_sample_info_t& info) {
  void* pointers[1] = {sample.get()};
  return eventually([&] { return dds_take(reader, pointers, &info, 1, 1) == 1; });
}

TEST(PlanResponseType, TradesDataKeysAndKeyHashesWithCyclonesOwnSertype) {
  Participant participant(test::domain(35));
  Topic<Response> own_topic(participant, "test/plan_response");
  UntypedTopic generic_topic(participant, "test/plan_response", &fivebar_PlanResponse_desc);
  const Qos qos = writer_qos(Profile::Command);
  Writer<Response> own_writer(participant, own_topic, qos);
  Reader<Response> own_reader(participant, own_topic, reader_qos(Profile::Command));
  const dds_entity_t generic_writer =
      dds_create_writer(participant.handle(), generic_topic.handle(), qos.get(), nullptr);
  const dds_entity_t generic_reader = dds_create_reader(
      participant.handle(), generic_topic.handle(), reader_qos(Profile::Command).get(), nullptr);
  ASSERT_GT(generic_writer, 0);
  ASSERT_GT(generic_reader, 0);
  ASSERT_TRUE(own_writer.wait_for_readers(2, kWait));  // ours and the generic reader
  ASSERT_TRUE(own_reader.wait_for_writers(2, kWait));

  std::mt19937_64 rng(11);
  const Sample<Response> sent = random_response(rng, 1004);
  // Ours to theirs: the data, then the end of its instance (a key-only message, key fields only).
  ASSERT_EQ(own_writer.write(*sent), Retcode::Ok);
  Sample<Response> got;
  dds_sample_info_t info{};
  ASSERT_TRUE(take_one(generic_reader, got, info));
  ASSERT_TRUE(info.valid_data);
  expect_same(*sent, *got);
  Sample<Response> own_copy;
  ASSERT_TRUE(take_one(own_reader.handle(), own_copy, info));
  expect_same(*sent, *own_copy);

  ASSERT_EQ(own_writer.unregister(*sent), Retcode::Ok);
  Sample<Response> notice;
  ASSERT_TRUE(take_one(generic_reader, notice, info));
  EXPECT_FALSE(info.valid_data);
  EXPECT_EQ(info.instance_state,
            DDS_IST_NOT_ALIVE_DISPOSED);  // command writers dispose what they unregister
  EXPECT_EQ(view(notice->client_id), view(sent->client_id));
  EXPECT_EQ(notice->request_id, sent->request_id);
  ASSERT_TRUE(take_one(own_reader.handle(), notice, info));  // our own reader saw it too

  // Theirs to ours, through a loan (our sertype allocates and frees the samples).
  const Sample<Response> back = random_response(rng, 1004);
  ASSERT_EQ(dds_write(generic_writer, back.get()), DDS_RETCODE_OK);
  ASSERT_TRUE(own_reader.wait_for_data(kWait));
  {
    const auto loan = own_reader.take_loan<4>();
    ASSERT_EQ(loan.size(), 1u);
    ASSERT_TRUE(loan.valid(0));
    expect_same(*back, loan[0]);
  }
  ASSERT_EQ(dds_unregister_instance(generic_writer, back.get()), DDS_RETCODE_OK);
  ASSERT_TRUE(take_one(own_reader.handle(), notice, info));
  EXPECT_FALSE(info.valid_data);
  EXPECT_EQ(info.instance_state, DDS_IST_NOT_ALIVE_DISPOSED);
  EXPECT_EQ(view(notice->client_id), view(back->client_id));
  EXPECT_EQ(notice->request_id, back->request_id);

  // The key hash of a sample: Cyclone's serdata of it (taken serialized) against ours.
  const dds_entity_t raw_reader = dds_create_reader(participant.handle(), generic_topic.handle(),
                                                    reader_qos(Profile::Command).get(), nullptr);
  ASSERT_GT(raw_reader, 0);
  ASSERT_TRUE(eventually([&] {
    dds_subscription_matched_status_t matched{};
    return dds_get_subscription_matched_status(raw_reader, &matched) == DDS_RETCODE_OK &&
           matched.current_count == 2;
  }));
  ASSERT_EQ(own_writer.write(*sent), Retcode::Ok);
  ddsi_serdata* theirs = nullptr;
  ASSERT_TRUE(
      eventually([&] { return dds_takecdr(raw_reader, &theirs, 1, &info, DDS_ANY_STATE) == 1; }));
  OwnSertype own;
  SerdataRef ours(ddsi_serdata_from_sample(own.type, SDK_DATA, sent.get()));
  ddsi_keyhash their_hash{};
  ddsi_keyhash our_hash{};
  ddsi_serdata_get_keyhash(theirs, &their_hash, false);
  ddsi_serdata_get_keyhash(ours.d, &our_hash, false);
  ddsi_serdata_unref(theirs);
  EXPECT_EQ(std::memcmp(their_hash.value, our_hash.value, sizeof our_hash.value), 0);
  EXPECT_EQ(dds_delete(raw_reader), DDS_RETCODE_OK);
  EXPECT_EQ(dds_delete(generic_reader), DDS_RETCODE_OK);
  EXPECT_EQ(dds_delete(generic_writer), DDS_RETCODE_OK);
}

// Two threads write replies through one writer at once, as plannerd's worker and its listener do
// (issue 18); every reply arrives whole.
TEST(PlanResponseType, RepliesWrittenFromTwoThreadsAtOnceArriveWhole) {
  Participant participant(test::domain(34));
  Topic<Response> topic(participant, "test/plan_response");
  Writer<Response> writer(participant, topic, writer_qos(Profile::Command));
  Reader<Response> reader(participant, topic, reader_qos(Profile::Command).keep_all());
  ASSERT_TRUE(writer.wait_for_readers(1, kWait));
  constexpr int kPerThread = 200;
  std::vector<Sample<Response>> sent;
  std::mt19937_64 rng(18);
  for (int i = 0; i < 2 * kPerThread; ++i) sent.push_back(random_response(rng, 100));
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (int i = t; i < 2 * kPerThread; i += 2) EXPECT_EQ(writer.write(*sent[i]), Retcode::Ok);
    });
  }
  for (auto& thread : threads) thread.join();
  std::map<std::uint64_t, const Response*> by_request;
  for (const auto& response : sent) by_request[response->request_id] = response.get();
  std::size_t received = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (received < sent.size() && std::chrono::steady_clock::now() < deadline) {
    if (!reader.wait_for_data(kWait)) continue;
    const auto loan = reader.take_loan<16>();
    for (std::size_t i = 0; i < loan.size(); ++i) {
      if (!loan.valid(i)) continue;
      ++received;
      const auto found = by_request.find(loan[i].request_id);
      ASSERT_NE(found, by_request.end());
      expect_same(*found->second, loan[i]);
    }
  }
  EXPECT_EQ(received, sent.size());
}

}  // namespace
}  // namespace fivebar::dds
