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
    <Internal>
      <!-- Command writers keep all (idl/README.md): they ask for acknowledgements once 4 MB are
           unacknowledged and block a write only past 8 MB, e.g. while the reader of a killed
           client waits for its lease to end (Cyclone's default would start blocking at 30 kB). -->
      <Watermarks><WhcHighInit>8MB</WhcHighInit><WhcHigh>8MB</WhcHigh></Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
