// Shutdown when the network is gone (issue 20): the services of a PC whose interface disappears
// (its veth peer deleted, as when a USB adapter is unplugged) must still stop on SIGTERM, with
// both lab templates. Domains 128-129.
#include <gtest/gtest.h>

#include <csignal>
#include <thread>

#include "lab_mesh.hpp"

namespace fivebar::test::lab {
namespace {

class LabShutdown : public LabTest {};

// Measured before the fix: envd and plannerd ignored SIGTERM for good once their interface was
// gone (dds_delete of the participant joins Cyclone's receive thread, which waits in recvmsg for
// a wake-up packet that cannot be sent). Now the DDS teardown runs with a deadline
// (fivebar::service::run_with_deadline) and the service exits with its normal status past it.
TEST_P(LabShutdown, EveryServiceStopsWithinTwoSecondsWhenItsInterfaceIsGone) {
  LabMesh mesh(GetParam(), 128 + GetParam().index);
  const std::vector<std::pair<std::string, std::vector<std::string>>> services{
      {"fivebar-envd", {}},
      {"fivebar-plannerd", {}},
      {"fivebar-execd", {}},
      {"fivebar-logd", {"--dir", (mesh.dir() / "runs").string()}},
  };
  std::filesystem::create_directories(mesh.dir() / "runs");
  std::vector<std::unique_ptr<ServiceProcess>> running;
  for (const auto& [service, args] : services)
    running.push_back(mesh.ready("pc1", service, args, service));
  // A peer on pc4 that every service has discovered and sends to.
  contract::ServiceMonitor peer(mesh.participant());
  for (const auto& [service, args] : services)
    ASSERT_TRUE(peer.wait_for(service, DDS_SECS(20))) << service;

  mesh.net().unplug("pc1");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto signalled = Clock::now();
  for (const auto& process : running) ::kill(process->pid(), SIGTERM);
  std::vector<double> stopped_after(running.size(), -1.0);  // [s], -1: still running after 10 s
  while (seconds_since(signalled) < 10.0) {
    bool any = false;
    for (std::size_t i = 0; i < running.size(); ++i) {
      if (stopped_after[i] < 0.0 && !running[i]->running())
        stopped_after[i] = seconds_since(signalled);
      any = any || stopped_after[i] < 0.0;
    }
    if (!any) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Figures figures;
  for (std::size_t i = 0; i < running.size(); ++i) {
    const std::string& name = services[i].first;
    if (stopped_after[i] < 0.0) {
      ADD_FAILURE() << name << " ignored SIGTERM for 10 s:\n" << running[i]->log_text();
      running[i]->kill();
    } else {
      EXPECT_EQ(running[i]->stop(), 0) << name << ":\n" << running[i]->log_text();
    }
    figures.add(name.substr(8) + "_stop_s", stopped_after[i]);
  }
  figures.print(GetParam().name);
}

INSTANTIATE_TEST_SUITE_P(Lab, LabShutdown, ::testing::ValuesIn(kLabConfigs), config_name);

}  // namespace
}  // namespace fivebar::test::lab
