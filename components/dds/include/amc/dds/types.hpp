// Which generated TopicDataType serializes which generated message type.
#pragma once

#include <amc/msg/commonPubSubTypes.h>
#include <amc/msg/estimatorPubSubTypes.h>
#include <amc/msg/mpcPubSubTypes.h>
#include <amc/msg/robotPubSubTypes.h>
#include <amc/msg/statusPubSubTypes.h>
#include <amc/msg/supervisorPubSubTypes.h>

namespace amc::dds {

template <class T>
struct TypeSupportOf;  // specialised below for every message of idl/

#define AMC_DDS_TYPE(Msg)                       \
  template <>                                   \
  struct TypeSupportOf<amc::msg::Msg> {         \
    using type = amc::msg::Msg##PubSubType;     \
  };
AMC_DDS_TYPE(State)
AMC_DDS_TYPE(AppliedInput)
AMC_DDS_TYPE(Push)
AMC_DDS_TYPE(MpcSettings)
AMC_DDS_TYPE(MpcStatus)
AMC_DDS_TYPE(GainSchedule)
AMC_DDS_TYPE(ModeCommand)
AMC_DDS_TYPE(TaskCommand)
AMC_DDS_TYPE(TaskResult)
AMC_DDS_TYPE(ComponentStatus)
AMC_DDS_TYPE(RtLoopStatus)
AMC_DDS_TYPE(ScheduleLinkStatus)
AMC_DDS_TYPE(ModelEstimate)
#undef AMC_DDS_TYPE

// Registers the TypeObjects of every AMC type (for type-aware tools such as
// amc-monitor and foreign DDS participants). Idempotent.
void register_type_objects();

}  // namespace amc::dds
