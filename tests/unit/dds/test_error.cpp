#include <gtest/gtest.h>

#include <set>
#include <string>

#include "dds_test_support.hpp"
#include "fivebar/dds/entity.hpp"
#include "fivebar/dds/error.hpp"

namespace fivebar::dds {
namespace {

template <Retcode C>
bool thrown_as(dds_return_t rc) {
  try {
    throw_error(rc, "ctx");
  } catch (const CodeError<C>&) {
    return true;
  } catch (const Error&) {
    return false;
  }
  return false;
}

TEST(DdsError, EveryRetcodeHasItsOwnNameAndMessageWithContext) {
  std::set<std::string> names;
  for (Retcode code : kAllRetcodes) {
    const auto rc = static_cast<dds_return_t>(code);
    EXPECT_EQ(to_retcode(rc), code);
    const std::string name{retcode_name(code)};
    EXPECT_TRUE(name.starts_with("DDS_RETCODE_")) << name;
    names.insert(name);
    if (code == Retcode::Ok) continue;
    try {
      throw_error(rc, "write to 'fivebar/x'");
      ADD_FAILURE() << "no throw for " << name;
    } catch (const Error& error) {
      EXPECT_EQ(error.code(), code);
      EXPECT_EQ(error.raw(), rc);
      const std::string what = error.what();
      EXPECT_NE(what.find("write to 'fivebar/x'"), std::string::npos) << what;
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_NE(what.find(dds_strretcode(rc)), std::string::npos) << what;
    }
  }
  EXPECT_EQ(names.size(), kAllRetcodes.size());
}

TEST(DdsError, EachCodeThrowsItsTypedException) {
  EXPECT_TRUE(thrown_as<Retcode::Timeout>(DDS_RETCODE_TIMEOUT));
  EXPECT_TRUE(thrown_as<Retcode::BadParameter>(DDS_RETCODE_BAD_PARAMETER));
  EXPECT_TRUE(thrown_as<Retcode::NotFound>(DDS_RETCODE_NOT_FOUND));
  EXPECT_TRUE(thrown_as<Retcode::InconsistentPolicy>(DDS_RETCODE_INCONSISTENT_POLICY));
  EXPECT_FALSE(thrown_as<Retcode::Timeout>(DDS_RETCODE_BAD_PARAMETER));
}

TEST(DdsError, UnknownCodeIsAGenericErrorThatKeepsTheNumber) {
  EXPECT_EQ(to_retcode(-77), Retcode::Error);
  try {
    throw_error(-77, "odd call");
    FAIL();
  } catch (const CodeError<Retcode::Error>& error) {
    EXPECT_EQ(error.raw(), -77);
    EXPECT_NE(std::string(error.what()).find("unknown return code -77"), std::string::npos)
        << error.what();
  }
}

TEST(DdsError, CheckPassesHandlesAndCountsThrough) {
  EXPECT_EQ(check(5, "count"), 5);
  EXPECT_EQ(status(123456), Retcode::Ok);
  EXPECT_EQ(status(DDS_RETCODE_TIMEOUT), Retcode::Timeout);
}

TEST(DdsError, RealCallFailureCarriesContext) {
  // A waitset cannot attach an entity that does not exist.
  Participant participant(test::domain(0));
  WaitSet waitset(participant);
  Entity none;
  try {
    waitset.attach(none, 0);
    FAIL();
  } catch (const Error& error) {
    EXPECT_NE(error.code(), Retcode::Ok);
    EXPECT_NE(std::string(error.what()).find("attach to waitset"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace fivebar::dds
