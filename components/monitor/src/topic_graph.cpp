#include "amc/monitor/topic_graph.hpp"

#include <algorithm>
#include <cstdio>

#include "amc/monitor/json.hpp"

namespace amc::monitor {

void TopicGraph::participant_found(const std::string& guid_prefix, const std::string& name) {
  participants_[guid_prefix] = name;
}

void TopicGraph::participant_authenticated(const std::string& guid_prefix, bool authorized) {
  authorized_[guid_prefix] = authorized;
}

void TopicGraph::participant_lost(const std::string& guid_prefix) {
  participants_.erase(guid_prefix);
  authorized_.erase(guid_prefix);
  std::erase_if(endpoints_, [&](const auto& e) { return e.second.participant == guid_prefix; });
}

void TopicGraph::endpoint_found(const std::string& guid, const std::string& guid_prefix, const std::string& topic,
                                const std::string& type, bool writer) {
  endpoints_[guid] = Endpoint{guid_prefix, topic, type, writer};
}

void TopicGraph::endpoint_lost(const std::string& guid) { endpoints_.erase(guid); }

std::vector<TopicGraph::Participant> TopicGraph::participants() const {
  std::vector<Participant> out;
  for (const auto& [prefix, name] : participants_) {
    const auto a = authorized_.find(prefix);
    out.push_back({name, prefix,
                   a == authorized_.end() ? std::string() : a->second ? "authenticated" : "refused at authentication"});
  }
  std::sort(out.begin(), out.end(), [](const Participant& a, const Participant& b) {
    return a.name != b.name ? a.name < b.name : a.guid_prefix < b.guid_prefix;
  });
  return out;
}

std::vector<TopicGraph::Topic> TopicGraph::topics() const {
  std::map<std::string, Topic> by_name;
  for (const auto& [guid, e] : endpoints_) {
    Topic& t = by_name[e.topic];
    t.name = e.topic;
    t.types.insert(e.type);
    ++(e.writer ? t.writers : t.readers);
  }
  std::vector<Topic> out;
  for (auto& [name, t] : by_name) out.push_back(std::move(t));
  return out;
}

namespace {
std::string joined(const std::set<std::string>& types) {
  std::string s;
  for (const std::string& t : types) {
    if (!s.empty()) s += " | ";
    s += t;
  }
  return s;
}
}  // namespace

std::string TopicGraph::text() const {
  std::string out;
  const auto ps = participants();
  out += "participants (" + std::to_string(ps.size()) + "):\n";
  for (const auto& p : ps) {
    out += "  " + (p.name.empty() ? std::string("(unnamed)") : p.name) + "  " + p.guid_prefix +
           (p.authentication.empty() ? std::string() : "  (" + p.authentication + ")") + "\n";
  }
  const auto ts = topics();
  std::size_t width = 5;
  for (const auto& t : ts) width = std::max(width, t.name.size());
  out += "topics (" + std::to_string(ts.size()) + "):\n";
  char buf[64];
  for (const auto& t : ts) {
    std::string line = "  " + t.name;
    line.append(width - t.name.size() + 2, ' ');
    std::snprintf(buf, sizeof buf, "%3zu writer%s %3zu reader%s  ", t.writers, t.writers == 1 ? " " : "s", t.readers,
                  t.readers == 1 ? " " : "s");
    line += buf;
    line += joined(t.types);
    out += line + "\n";
  }
  return out;
}

std::string TopicGraph::json() const {
  Json ps = Json::array(), ts = Json::array();
  for (const auto& p : participants()) {
    Json j{{"name", p.name}, {"guid_prefix", p.guid_prefix}};
    if (!p.authentication.empty()) j["authentication"] = p.authentication;
    ps.push_back(std::move(j));
  }
  for (const auto& t : topics()) {
    ts.push_back({{"name", t.name}, {"types", t.types}, {"writers", t.writers}, {"readers", t.readers}});
  }
  return dump({{"participants", std::move(ps)}, {"topics", std::move(ts)}});
}

}  // namespace amc::monitor
