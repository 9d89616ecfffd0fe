"""DCP 1.0 (Distributed Co-Simulation Protocol, Modelica Association) over UDP/IPv4: the PDUs (pdu),
the slave description (dcpx), the shared-key authentication extension (auth), a slave serving any
Unit (slave), the master's side of a remote slave (master: DcpUnit) and the `serve` command
(commands). docs/hil.md explains it for the device side."""
