<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fixture for the config tests: only its existence is checked there. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="amc_loopback" is_default_profile="true">
      <rtps/>
    </participant>
  </profiles>
</dds>
