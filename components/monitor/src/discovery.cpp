#include "amc/monitor/discovery.hpp"

namespace amc::monitor {

void DiscoveredGraph::participant_found(const std::string& guid_prefix, const std::string& name) {
  std::lock_guard lock(mutex_);
  graph_.participant_found(guid_prefix, name);
}

void DiscoveredGraph::participant_lost(const std::string& guid_prefix) {
  std::lock_guard lock(mutex_);
  graph_.participant_lost(guid_prefix);
}

void DiscoveredGraph::endpoint_found(const std::string& guid, const std::string& guid_prefix, const std::string& topic,
                                     const std::string& type, bool writer) {
  std::lock_guard lock(mutex_);
  graph_.endpoint_found(guid, guid_prefix, topic, type, writer);
}

void DiscoveredGraph::endpoint_lost(const std::string& guid) {
  std::lock_guard lock(mutex_);
  graph_.endpoint_lost(guid);
}

void DiscoveredGraph::participant_authenticated(const std::string& guid_prefix, bool authorized) {
  std::lock_guard lock(mutex_);
  graph_.participant_authenticated(guid_prefix, authorized);
}

void DiscoveredGraph::exclude(const std::string& guid_prefix) {
  std::lock_guard lock(mutex_);
  excluded_ = guid_prefix;
}

TopicGraph DiscoveredGraph::snapshot() const {
  std::lock_guard lock(mutex_);
  TopicGraph g = graph_;
  if (!excluded_.empty()) g.participant_lost(excluded_);
  return g;
}

}  // namespace amc::monitor
