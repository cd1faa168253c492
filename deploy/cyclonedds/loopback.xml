<?xml version="1.0" encoding="UTF-8"?>
<!-- Loopback only, multicast off: tests, CI and benchmarks (DESIGN.md §7). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="false" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
