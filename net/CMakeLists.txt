# net: not built yet (see DESIGN.md); this module's library arrives with its issue.
