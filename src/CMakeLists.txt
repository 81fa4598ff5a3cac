# Compiled back-ends of qdgrasp live here, one folder per module (src/<module>/), each adding a
# library target qdgrasp_<component> (alias qdgrasp::<component>) and appending it to
# QDGRASP_COMPONENT_TARGETS so that the umbrella target and the install export pick it up.
# The QD core (include/qdgrasp/qd) is header-only and has no compiled part.
