# The layering of CMakeLists.txt (one target per concern, docs/build.md "Layering") as tests:
# - Layering.BackEdge.<c>: for every concern c and every concern f that c may not use, a probe
#   source of target urbanflight_<c>'s flags and include roots that includes a header of f must
#   fail to compile, and fail on exactly that header (not for another reason).
# - Layering.BuildsAloneInOrder: a scratch tree of the library alone builds each concern target
#   in dependency order, and after each step exactly the archives of its closure exist.
# Not in the sanitizer tree (the result does not depend on the runtime).
if(URBANFLIGHT_SANITIZE)
  return()
endif()

# The transitive closure of each concern's dependencies, from the table in CMakeLists.txt.
foreach(c IN LISTS URBANFLIGHT_CONCERNS)
  set(closure ${URBANFLIGHT_DEPS_${c}})
  set(changed TRUE)
  while(changed)
    set(changed FALSE)
    foreach(d IN LISTS closure)
      foreach(dd IN LISTS URBANFLIGHT_DEPS_${d})
        if(NOT dd IN_LIST closure)
          list(APPEND closure ${dd})
          set(changed TRUE)
        endif()
      endforeach()
    endforeach()
  endwhile()
  set(URBANFLIGHT_CLOSURE_${c} ${closure})
endforeach()

foreach(c IN LISTS URBANFLIGHT_CONCERNS)
  set(probes "")
  foreach(f IN LISTS URBANFLIGHT_CONCERNS)
    if(f STREQUAL c OR f IN_LIST URBANFLIGHT_CLOSURE_${c})
      continue()
    endif()
    file(GLOB headers RELATIVE "${PROJECT_SOURCE_DIR}/include" "${PROJECT_SOURCE_DIR}/include/urbanflight/${f}/*.hpp")
    list(SORT headers)
    list(GET headers 0 header)
    set(src "${CMAKE_CURRENT_BINARY_DIR}/probe_${c}_uses_${f}.cpp")
    file(WRITE "${src}.in" "// Back-edge probe: concern ${c} including a header of ${f}, which it may not use.\n#include \"${header}\"\nint layering_probe_${c}_${f}() { return 0; }\n")
    configure_file("${src}.in" "${src}" COPYONLY)
    add_library(layering_probe_${c}_${f} OBJECT EXCLUDE_FROM_ALL "${src}")
    target_link_libraries(layering_probe_${c}_${f} PRIVATE urbanflight_${c})
    urbanflight_concern_flags(layering_probe_${c}_${f})
    list(APPEND probes "layering_probe_${c}_${f}=${header}")
  endforeach()
  if(probes)
    string(REPLACE ";" "," probes_arg "${probes}")
    add_test(NAME Layering.BackEdge.${c}
      COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} "-DPROBES=${probes_arg}"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/back_edges.cmake)
    set_tests_properties(Layering.BackEdge.${c} PROPERTIES TIMEOUT 300 RESOURCE_LOCK urbanflight_build_tree)
  endif()
endforeach()

set(order_arg "")
foreach(c IN LISTS URBANFLIGHT_CONCERNS)
  string(REPLACE ";" "+" cl "${URBANFLIGHT_CLOSURE_${c}}")
  list(APPEND order_arg "${c}:${cl}")
endforeach()
string(REPLACE ";" "," order_arg "${order_arg}")
add_test(NAME Layering.BuildsAloneInOrder
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_BINARY_DIR}/layering_alone -DGENERATOR=${CMAKE_GENERATOR}
    "-DORDER=${order_arg}" -P ${CMAKE_CURRENT_SOURCE_DIR}/build_alone.cmake)
set_tests_properties(Layering.BuildsAloneInOrder PROPERTIES TIMEOUT 1200)
