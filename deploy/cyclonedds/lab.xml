<?xml version="1.0" encoding="UTF-8"?>
<!-- Lab LAN template. Copy to /etc/fivebar/cyclonedds.xml and set the interface of the robot
     network (here through the environment: FIVEBAR_DDS_INTERFACE=enp3s0, which Cyclone expands
     as ${FIVEBAR_DDS_INTERFACE}). Multicast discovery stays on for a LAN; where the switch
     blocks multicast, set AllowMulticast to false and list the lab PCs as Peers. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${FIVEBAR_DDS_INTERFACE}" />
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>
      <!-- Participants announce themselves every second (Cyclone's default: 30 s), so a PC that
           was cut off for longer than the 10 s lease is found again within about a second of its
           link coming back (4.5 s otherwise, docs/lab-figures.md); one multicast datagram per participant and second. -->
      <SPDPInterval>1s</SPDPInterval>
      <!-- <Peers><Peer address="192.0.2.10"/></Peers> -->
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
