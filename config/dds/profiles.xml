<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profiles of AMC. Every QoS of the system lives here, not in code:
  the code only names a profile. Loaded by components/dds before any entity is
  created (config/system.toml, [dds] profiles_file).

  Participants:
    amc_loopback   the default: all traffic stays on this host. UDPv4 bound to
                   127.0.0.1 only, plus shared memory; discovery by unicast to
                   127.0.0.1, so not even discovery multicasts anywhere.
    amc_multihost_robot, amc_multihost_planner
                   two hosts (config/two_hosts/): the robot's (amc-sim,
                   amc-rt-loop) at 10.77.0.1 and the planner's (amc-mpc,
                   amc-supervisor, amc-estimator) at 10.77.0.2, as
                   the two-host demo of deploy/amc makes them in two network
                   namespaces. UDPv4 bound to the host's own address only,
                   discovery by unicast to both addresses, no multicast and
                   no shared memory (namespaces on one machine share
                   /dev/shm, and a link test must cross the link). On two
                   real computers: put their addresses here (four places
                   each, marked "robot" and "planner").
    amc_secure     not a participant's own: DDS Security's builtin plugins
                   (authentication by certificate, access by signed
                   permissions, AES-GCM encryption), added on top of the
                   participant profile when the system file has a
                   [dds.security] table. Each process adds its identity's
                   files from certs_dir (deploy/amc certs makes them); the
                   signed governance document there says what is protected.
  Every participant of one system must use the same transport set: a UDP+SHM
  participant does not discover an SHM-only one.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>amc_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- Initial peers without a port probe participant indices 0..N-1 on
             this host; the default of 4 is fewer than the processes of one system. -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>amc_udp_robot_host</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>10.77.0.1</address></interfaceWhiteList>  <!-- robot -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <!-- Every RTPS message in one Ethernet frame: larger samples are
             fragmented by DDS, not by IP. A lost IP fragment leaves the rest
             of its datagram in the kernel's reassembly queue for 30 s; at 10 %
             loss that queue (4 MB) filled within 9 s and then refused every
             fragmented datagram, schedules included, for 24 s. -->
        <maxMessageSize>1400</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>amc_udp_planner_host</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>10.77.0.2</address></interfaceWhiteList>  <!-- planner -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <!-- Every RTPS message in one Ethernet frame: larger samples are
             fragmented by DDS, not by IP. A lost IP fragment leaves the rest
             of its datagram in the kernel's reassembly queue for 30 s; at 10 %
             loss that queue (4 MB) filled within 9 s and then refused every
             fragmented datagram, schedules included, for 24 s. -->
        <maxMessageSize>1400</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>amc_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="amc_loopback" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>amc_udp_loopback</transport_id>
          <transport_id>amc_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- A participant that (re)starts is found by the running ones only
               at their next periodic announcement: with Fast DDS's 3 s the
               restarted MPC waited 0.3 to 3.3 s for its first State, with
               0.5 s it waits at most about 0.6 s. A dead participant is
               forgotten after 5 s instead of 20. -->
          <discovery_config>
            <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <!-- Unicast-only discovery: announce on 127.0.0.1, ask 127.0.0.1.
               With no multicast locator given, none is created. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="amc_multihost_robot">
      <rtps>
        <userTransports>
          <transport_id>amc_udp_robot_host</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>10.77.0.1</address></udpv4></locator>  <!-- robot -->
        </defaultUnicastLocatorList>
        <builtin>
          <!-- As amc_loopback: a restarted component is found within 0.5 s;
               a link cut shorter than the 5 s lease loses no participant. -->
          <discovery_config>
            <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.77.0.1</address></udpv4></locator>  <!-- robot -->
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>10.77.0.1</address></udpv4></locator>  <!-- robot: the host's other components -->
            <locator><udpv4><address>10.77.0.2</address></udpv4></locator>  <!-- planner -->
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="amc_multihost_planner">
      <rtps>
        <userTransports>
          <transport_id>amc_udp_planner_host</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>10.77.0.2</address></udpv4></locator>  <!-- planner -->
        </defaultUnicastLocatorList>
        <builtin>
          <!-- As amc_loopback: a restarted component is found within 0.5 s;
               a link cut shorter than the 5 s lease loses no participant. -->
          <discovery_config>
            <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.77.0.2</address></udpv4></locator>  <!-- planner -->
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>10.77.0.2</address></udpv4></locator>  <!-- planner: the host's other components -->
            <locator><udpv4><address>10.77.0.1</address></udpv4></locator>  <!-- robot -->
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <!-- Measured and true state: newest only, lost samples are replaced by the
         next. The deadline makes a silent source visible to its readers. -->
    <participant profile_name="amc_secure">
      <rtps>
        <propertiesPolicy>
          <properties>
            <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
            <property><name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value></property>
            <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
            <!-- AMC's, not passed to Fast DDS: the participant's UDP
                 transports carry messages of up to this size. The
                 authentication handshake sends the certificate, the signed
                 permissions and the discovery data in one message of about
                 4 KB that Fast DDS never fragments, so the multi-host
                 profiles' 1400 bytes would fail it. Larger messages are
                 fragmented by IP again (see amc_udp_robot_host). -->
            <property><name>amc.security.udp_max_message_size</name><value>8192</value></property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>

    <data_writer profile_name="state">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>100000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
    </data_writer>
    <data_reader profile_name="state">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>100000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
    </data_reader>

    <!-- A stream where every sample counts while the peer is there (applied
         inputs, MPC status, RT statistics, task results, pushes). -->
    <data_writer profile_name="stream">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
      <!-- A reliable sample is acknowledged after the writer's next heartbeat:
           with Fast DDS's 3 s period amc-ctl waited 3.7 s for a mode command's
           acknowledgment; with 0.1 s, well under a second. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="stream">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Settings, mode commands and tasks: reliable and transient-local, so a
         component that starts (or restarts) late gets the one in force; and
         the supervisor's answers, so an amc-ctl matched late still gets its. -->
    <data_writer profile_name="command">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <!-- A reliable sample is acknowledged after the writer's next heartbeat:
           with Fast DDS's 3 s period amc-ctl waited 3.7 s for a mode command's
           acknowledgment; with 0.1 s, well under a second. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="command">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
    </data_reader>

    <!-- Large samples whose size varies with the horizon (gain schedules,
         predicted trajectories): newest only, memory reused, not preallocated
         at the type's unbounded maximum. -->
    <data_writer profile_name="bulk">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="bulk">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Gain schedules to an RT loop on another host: newest only, best
         effort, never resent. A schedule is of use for the RT loop's age limit
         (0.1 s) and the next one follows within 5 ms: one resent after a loss
         comes later than the next fresh one. -->
    <data_writer profile_name="schedule">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="schedule">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- Component heartbeats: the liveliness lease shows a dead or stopped
         process within a second, the deadline a frozen main loop. -->
    <data_writer profile_name="heartbeat">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <deadline><period><sec>2</sec><nanosec>0</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
    </data_writer>
    <data_reader profile_name="heartbeat">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <deadline><period><sec>2</sec><nanosec>0</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration></liveliness>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
    </data_reader>
  </profiles>
</dds>
