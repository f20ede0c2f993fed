"""The launcher: starts every node of the graph as its own process, handshake, time modes,
run folder and summary."""
