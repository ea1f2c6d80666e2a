# Machine ceilings for the roofline (perf/roofline.py): FMA peak and STREAM triad with the
# project's flags. Run: build/release/perf/ceilings/jetsph_ceilings perf/ceilings/ceilings.json
add_executable(jetsph_ceilings ceilings.cpp)
target_link_libraries(jetsph_ceilings PRIVATE jetsph_options)
