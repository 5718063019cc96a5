# The live view: every topic of the graph, live, to Foxglove or Lichtblick over the Foxglove
# WebSocket protocol (docs/live.md). Included by a graph with view=true.
args:
  view_address: {default: 127.0.0.1, description: "the address the live view listens on (0.0.0.0: the network)"}
  view_port: {default: 8765, description: "the live view's TCP port"}
components:
  - name: view
    type: foxglove_bridge
    params: {address: "${view_address}", port: "${view_port}"}
