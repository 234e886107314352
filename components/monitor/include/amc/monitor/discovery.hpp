// The TopicGraph of what DDS discovery reports (dds::DiscoveryListener feeds
// it from a DDS thread; snapshot() may be called from any other), with the
// monitor's own participant left out.
#pragma once

#include <mutex>
#include <string>

#include "amc/dds/discovery.hpp"
#include "amc/monitor/topic_graph.hpp"

namespace amc::monitor {

class DiscoveredGraph final : public dds::DiscoverySink {
 public:
  void participant_found(const std::string& guid_prefix, const std::string& name) override;
  void participant_lost(const std::string& guid_prefix) override;
  void endpoint_found(const std::string& guid, const std::string& guid_prefix, const std::string& topic,
                      const std::string& type, bool writer) override;
  void endpoint_lost(const std::string& guid) override;
  void participant_authenticated(const std::string& guid_prefix, bool authorized) override;

  // Leaves this participant (our own) out of snapshot().
  void exclude(const std::string& guid_prefix);
  TopicGraph snapshot() const;

 private:
  mutable std::mutex mutex_;
  TopicGraph graph_;
  std::string excluded_;
};

}  // namespace amc::monitor
