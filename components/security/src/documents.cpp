#include "amc/security/documents.hpp"

#include <vector>

#include "amc/dds/topics.hpp"

namespace amc::security {

namespace {

struct TopicAccess {
  std::string_view name;
  dds::Access access;
};

std::vector<TopicAccess> topic_access() {
  std::vector<TopicAccess> out;
  dds::topics::for_each([&](const auto& def) { out.push_back({def.name, def.access}); });
  return out;
}

std::string full_name(std::string_view prefix, std::string_view topic) {
  return prefix.empty() ? std::string(topic) : std::string(prefix) + "/" + std::string(topic);
}

std::string topics_element(const std::vector<std::string>& names, const char* indent) {
  std::string s = std::string(indent) + "<topics>\n";
  for (const std::string& n : names) s += std::string(indent) + "  <topic>" + n + "</topic>\n";
  return s + indent + "</topics>\n";
}

constexpr const char* xml_head =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"";

}  // namespace

std::string governance_xml(int domain_id) {
  const std::string id = std::to_string(domain_id);
  // Fast DDS reads the elements in the order of the spec's schema.
  return std::string(xml_head) +
         " xsi:noNamespaceSchemaLocation=\"omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n"
         "      <domains><id>" + id + "</id></domains>\n"
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

std::string permissions_xml(dds::Identity identity, int domain_id, std::string_view topic_prefix,
                            std::string_view not_before, std::string_view not_after) {
  std::vector<std::string> publish, subscribe;
  for (const TopicAccess& t : topic_access()) {
    if (t.access.writers.contains(identity)) publish.push_back(full_name(topic_prefix, t.name));
    if (identity == dds::Identity::observer || t.access.readers.contains(identity)) {
      subscribe.push_back(full_name(topic_prefix, t.name));
    }
  }
  std::string rule = "        <domains><id>" + std::to_string(domain_id) + "</id></domains>\n";
  if (!publish.empty()) rule += "        <publish>\n" + topics_element(publish, "          ") + "        </publish>\n";
  if (!subscribe.empty()) {
    rule += "        <subscribe>\n" + topics_element(subscribe, "          ") + "        </subscribe>\n";
  }
  return std::string(xml_head) +
         " xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n"
         "    <grant name=\"" + std::string(dds::to_string(identity)) + "\">\n"
         "      <subject_name>" + dds::subject_rfc2253(identity) + "</subject_name>\n"
         "      <validity><not_before>" + std::string(not_before) + "</not_before><not_after>" +
         std::string(not_after) + "</not_after></validity>\n"
         "      <allow_rule>\n" + rule +
         "      </allow_rule>\n"
         "      <default>DENY</default>\n"
         "    </grant>\n"
         "  </permissions>\n"
         "</dds>\n";
}

std::string access_table_markdown() {
  std::string s = "| topic | written by | read by |\n|---|---|---|\n";
  auto list = [](dds::Identities set) {
    std::string out;
    for (dds::Identity i : dds::all_identities) {
      if (set.contains(i)) out += (out.empty() ? "" : ", ") + std::string(dds::to_string(i));
    }
    return out.empty() ? std::string("—") : out;
  };
  for (const TopicAccess& t : topic_access()) {
    s += "| `" + std::string(t.name) + "` | " + list(t.access.writers) + " | " + list(t.access.readers) + " |\n";
  }
  return s + "\nThe observer (amc-monitor) reads every topic and writes none.\n";
}

}  // namespace amc::security
