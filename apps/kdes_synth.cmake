# The synth layer's object library is called kdes_synth (src/synth) and its installed library
# kdes::synth (libkdes_synth.so), so the app's target is kdes_synth_app; the installed binary
# is still named kdes_synth.
kdes_add_app(kdes_synth_app ${CMAKE_CURRENT_SOURCE_DIR}/kdes_synth.cpp)
target_link_libraries(kdes_synth_app PRIVATE kdes::synth)
set_target_properties(kdes_synth_app PROPERTIES OUTPUT_NAME kdes_synth)
