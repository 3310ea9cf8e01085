<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS 2.9 QoS profiles of the HOV stack. Load with FASTRTPS_DEFAULT_PROFILES_FILE=this file
     or DomainParticipantFactory::load_XML_profiles_file. The deadline of the control topics here
     (0.25 s) is for tools; the nodes replace it by deadline_periods x the scenario's control period
     (deploy/config/*.yaml, default 2.5 periods: one late sample is tolerated, two are a miss). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>hov_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <!-- The nodes' participant: UDPv4 only. Fast DDS's shared-memory transport does not always
         recover when a peer process is SIGKILLed mid-run (eProsima/Fast-DDS#5469): once in a full
         suite run, a restarted dynamics controller's wrenches never reached the allocator. UDP on
         loopback survives kills and restarts. hov_participant_shm is the fast variant for
         latency work on one host. -->
    <participant profile_name="hov_participant">
      <rtps>
        <name>hov</name>
        <!-- Bounds on the endpoints participants may announce (issue 21): 64 readers and 64
             writers per participant (the widest program, the recorder, has one reader per topic,
             10). Fast DDS 2.9 enforces them on the total, 64 x the participants it keeps (its
             proxy pools), so they bound memory where the participants are bounded: every secured
             program (--max-participants, sized by hov_launch). One more is not matched. -->
        <allocation>
          <total_readers><initial>0</initial><maximum>64</maximum><increment>1</increment></total_readers>
          <total_writers><initial>0</initial><maximum>64</maximum><increment>1</increment></total_writers>
        </allocation>
        <userTransports><transport_id>hov_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <!-- Multi-host use: hov_participant as it is (UDPv4 only: between hosts shared memory cannot
         carry data, and test hosts made of network namespaces share /dev/shm, so a shared-memory
         path would survive a cut link). Two per-host settings adapt it without a per-host copy of
         this file, given by the launcher from the stack file's hosts (or by hand, as the
         programs' options with two leading dashes):
           interface allow-list:  option interface 192.168.10.2   (adds to the UDPv4 interfaceWhiteList)
           Discovery Server:      option discovery-server 192.168.10.1:11811, repeated for 192.168.10.2:11811
         A fixed installation can instead write them here: <interfaceWhiteList><address>..</address>
         </interfaceWhiteList> in a transport_descriptor, and a profile like the one below. -->

    <!-- Discovery Server variant for networks where multicast is not allowed: the participant is
         a CLIENT of server 0 (GUID prefix of `fast-discovery-server -i 0`) at 127.0.0.1:11811;
         copy it with your servers' addresses (one RemoteServer per server, prefix 44.53.0N...
         for id N). The option discovery-server replaces this list. No multicast locators are used. -->
    <participant profile_name="hov_participant_discovery_client">
      <rtps>
        <name>hov</name>
        <!-- the endpoint bounds of hov_participant -->
        <allocation>
          <total_readers><initial>0</initial><maximum>64</maximum><increment>1</increment></total_readers>
          <total_writers><initial>0</initial><maximum>64</maximum><increment>1</increment></total_writers>
        </allocation>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>127.0.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
        <userTransports><transport_id>hov_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- One host, fastest delivery: Fast DDS's builtin transports (shared memory, UDPv4) and data
         sharing for the per-period control topics. hov.data_sharing = on makes every writer and
         reader of a non-keyed bounded type (state, reference, current estimate, speed command,
         wrench, thruster command, allocation status) use data sharing, kind ON, so one
         that cannot is an error at creation instead of a silent fall back (common/middleware/dds.hpp);
         keyed health and status go by the transports. Every other profile has data sharing off: it
         bypasses the transport, and test hosts made of network namespaces share /dev/shm. Not with
         DDS Security (Fast DDS refuses data sharing then: the node says so at start). -->
    <participant profile_name="hov_participant_shm">
      <rtps>
        <name>hov</name>
        <propertiesPolicy>
          <properties>
            <property><name>hov.data_sharing</name><value>on</value></property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>
    <!-- The same without data sharing: every topic by the shared-memory transport (what
         hov_participant_shm was before issue 19; hov_latency option data-sharing off). -->
    <participant profile_name="hov_participant_shm_transport">
      <rtps>
        <name>hov</name>
      </rtps>
    </participant>

    <!-- Data sharing is OFF in every profile below, stated: Fast DDS's default (AUTOMATIC) would
         deliver the non-keyed control topics by data sharing between processes of one host by
         itself, bypassing the participant's transport. The nodes' middleware switches it ON for the
         control topics of a participant whose profile says hov.data_sharing = on (above). -->
    <!-- Resource limits: health is keyed by vehicle and thruster, status by vehicle and component;
         Fast DDS's default of 10 instances per reader would make an eleventh key (another vehicle,
         or garbage) silently push out a real fault. The control topics are not keyed (one instance:
         max_samples is the history depth; it is also the size of a data-sharing writer's pool). -->

    <!-- state, reference, current estimate, speed command, wrench, thruster command. Durability
         VOLATILE, stated (Fast DDS's default for writers is TRANSIENT_LOCAL): a control sample is
         good for the period it is published in, a late joiner (a restarted stage) must start from
         the live stream, never from a writer's history of old states or commands. -->
    <data_writer profile_name="control_writer">
      <topic>
        <!-- 32 samples kept for repairs: 3.2 s at 10 Hz, 0.16 s of a lockstep run at 200 steps/s,
             either well beyond a repair's 50 ms heartbeat -->
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
        <resourceLimitsQos><max_samples>32</max_samples><max_instances>1</max_instances><max_samples_per_instance>32</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>250000000</nanosec></period></deadline>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- Heartbeat every 50 ms (Fast DDS's default: 3 s). A reliable reader learns of a lost
           datagram only from a heartbeat and holds back every later sample until the repair: with
           3 s, one datagram lost under a flood stalled a stage for up to 3 s, and a repair later
           than the writer's history (then 10 samples, 1 s at 10 Hz) lost the sample. Heartbeats are sent only
           while a sample is unacknowledged. Test: DdsTypes.AControlSampleLostInTransit... -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="control_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
        <resourceLimitsQos><max_samples>10</max_samples><max_instances>1</max_instances><max_samples_per_instance>10</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>250000000</nanosec></period></deadline>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <!-- control_reader on a participant with hov.data_sharing on (the middleware picks this twin
         for the control topics there): best effort. Data sharing reads the writer's pool in place,
         so there is no datagram to lose and nothing a repair could bring back (a reader that falls
         behind the writer's 32 samples loses them either way); reliable
         acknowledgements over the transport only cost time: end-to-end p50 352-357 us against
         501 us reliable, 476-493 us by the shared-memory transport (docs/BENCHMARKS.md, issue 19).
         The writers stay reliable, so a reliable reader elsewhere (a tool over UDP) still matches
         them and gets its repairs. A writer without data sharing (a tool on hov_participant, e.g.
         hov_bag play) reaches these readers by the transport, best effort: no repairs. -->
    <data_reader profile_name="control_reader_data_sharing">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
        <resourceLimitsQos><max_samples>10</max_samples><max_instances>1</max_instances><max_samples_per_instance>10</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>250000000</nanosec></period></deadline>
        <data_sharing><kind>ON</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- thruster health: a late joiner learns the current faults (one sample per thruster key);
         a lost fault sample repaired within 50 ms, as for the control writers -->
    <data_writer profile_name="health_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1024</max_samples><max_instances>1024</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="health_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1024</max_samples><max_instances>1024</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- component status: once a second from every node, no deadline; the latest per component -->
    <data_writer profile_name="status_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1024</max_samples><max_instances>1024</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="status_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>1024</max_samples><max_instances>1024</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- monitors and recorders: every sample of a run from when they join (VOLATILE: the control
         writers keep no history for late joiners; health and status come TRANSIENT_LOCAL through
         their own profiles' writers), deep history: 1000 samples of a topic, over every vehicle
         of the domain (100 s of one vehicle at 10 Hz; readers take them as they arrive) -->
    <data_reader profile_name="monitor_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
        <resourceLimitsQos><max_samples>1000</max_samples><max_instances>1</max_instances><max_samples_per_instance>1000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <!-- monitor_reader on a participant with hov.data_sharing on: reliable, by the transport, data
         sharing OFF. A tool that must see every sample (monitor, recorder, topic tool, latency
         probe) keeps its repairs and its deep history: a data-sharing reader's history points into
         the writer's 32-sample pool, and samples overwritten there are dropped without a
         sample-lost report. -->
    <data_reader profile_name="monitor_reader_data_sharing">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
        <resourceLimitsQos><max_samples>1000</max_samples><max_instances>1</max_instances><max_samples_per_instance>1000</max_samples_per_instance></resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
