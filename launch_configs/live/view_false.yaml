# No live view (view=false). Included by a graph with view=false.
args:
  view_address: {default: 127.0.0.1, description: "unused without the live view"}
  view_port: {default: 8765, description: "unused without the live view"}
components: []
