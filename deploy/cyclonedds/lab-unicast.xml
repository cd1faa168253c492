<?xml version="1.0" encoding="UTF-8"?>
<!-- Lab LAN template without multicast, for switches that block it. Copy to
     /etc/fivebar/cyclonedds.xml, list every lab PC as a Peer (here the virtual lab's PCs,
     tests/lab/lab_net.sh: 10.231.0.1-4), and set the interface of the robot network through the
     environment (FIVEBAR_DDS_INTERFACE=enp3s0, which Cyclone expands as ${FIVEBAR_DDS_INTERFACE}).
     Discovery goes to each Peer's ports of participant indices 0 .. MaxAutoParticipantIndex: keep
     it above the number of DDS processes (services and CLI calls at once) of the busiest PC. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${FIVEBAR_DDS_INTERFACE}" multicast="false" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <!-- Participants announce themselves every second (Cyclone's default: 30 s), so a PC that
           was cut off for longer than the 10 s lease is found again within about a second of its
           link coming back (4.5 s otherwise, docs/lab-figures.md); one datagram per participant, second, Peer and participant index: 132 here. -->
      <SPDPInterval>1s</SPDPInterval>
      <Peers>
        <Peer address="10.231.0.1" />
        <Peer address="10.231.0.2" />
        <Peer address="10.231.0.3" />
        <Peer address="10.231.0.4" />
      </Peers>
    </Discovery>
    <Internal>
      <!-- Joint state at 1 kHz: keep socket buffers large enough for bursts. -->
      <SocketReceiveBufferSize min="2MB" />
      <!-- A writer deleted with unacknowledged data waits this long for its readers (Cyclone's
           default: 1 s, per writer): with the network gone a service's stop took 2.5 s. -->
      <WriterLingerDuration>200ms</WriterLingerDuration>
      <!-- Command writers keep all (idl/README.md): they ask for acknowledgements once 4 MB are
           unacknowledged and block a write only past 8 MB, e.g. while the reader of a killed
           client waits for its lease to end (Cyclone's default would start blocking at 30 kB). -->
      <Watermarks><WhcHighInit>8MB</WhcHighInit><WhcHigh>8MB</WhcHigh></Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
