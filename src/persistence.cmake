# Persistence: explicit save/load of the global map and its life-long layer.
target_sources(evigrid_core PRIVATE ${CMAKE_CURRENT_LIST_DIR}/map_store.cpp)
# Atomic file writes (the map store, the recorder and the tools' outputs).
target_sources(evigrid_core PRIVATE ${CMAKE_CURRENT_LIST_DIR}/atomic_file.cpp)
