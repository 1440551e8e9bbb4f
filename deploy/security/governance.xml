<?xml version="1.0" encoding="UTF-8"?>
<!--
  mrtmp's DDS-Security governance (make-security.sh signs it with the permissions CA into
  governance.p7s). Element order matters: Fast DDS 2.9 parses it without a schema.

  - Only authenticated participants join a domain (certificates from identity_ca.pem).
  - Discovery and liveliness are encrypted, so an observer on the wire learns neither topic
    types nor endpoints.
  - Every mrtmp topic is access-controlled for reading and writing (permissions_<id>.p7s
    say who may do what); payloads are encrypted and submessages signed with origin
    authentication: a MAC per receiver besides the one of the writer's key, which every
    reader holds, so that a reader (every identity may read every topic) cannot forge
    the writer's submessages.
  - Any other topic has no rule here, so no participant may create it.
-->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>mrtmp/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN_WITH_ORIGIN_AUTHENTICATION</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
