# The pure libraries: plain C++/Eigen, no DDS. Components are thin adapters on them.
add_subdirectory(bag)
add_subdirectory(learning)
add_subdirectory(execution)
add_subdirectory(raven)
add_subdirectory(vision)
add_subdirectory(security)
add_subdirectory(study)
add_subdirectory(live)
