// The DDS Security documents of a system, made from the topic table
// (amc/dds/topics.hpp) and the system file's domain and topic prefix: the
// governance (what is protected, and how) and one permissions document per
// identity (what it may write and read). deploy/amc certs signs them.
#pragma once

#include <string>
#include <string_view>

#include "amc/dds/access.hpp"

namespace amc::security {

// Every topic: discovery, liveliness and samples encrypted and authenticated,
// reading and writing by permission only, no unauthenticated participant.
std::string governance_xml(int domain_id);

// Least privilege: the topics the identity writes and reads in the table
// (an observer: reads every topic, writes none); everything else denied.
// not_before / not_after as the DDS Security spec writes them (YYYY-MM-DDThh:mm:ss).
std::string permissions_xml(dds::Identity identity, int domain_id, std::string_view topic_prefix,
                            std::string_view not_before, std::string_view not_after);

// Who writes and reads each topic, as a Markdown table (the README's).
std::string access_table_markdown();

}  // namespace amc::security
