# Project-wide compile options, applied per target (no global flags).
add_library(lincov_mc_options INTERFACE)
add_library(lincov_mc::options ALIAS lincov_mc_options)
target_compile_features(lincov_mc_options INTERFACE cxx_std_20)
target_compile_options(lincov_mc_options INTERFACE
  $<BUILD_INTERFACE:-Wall -Wextra -Wpedantic>
  # No FMA contraction and no fast-math: the same seed gives the same bits (docs/numerics.md).
  $<BUILD_INTERFACE:-ffp-contract=off>)
if(LINCOV_MC_NATIVE)
  target_compile_options(lincov_mc_options INTERFACE $<BUILD_INTERFACE:-march=native>)
endif()
if(LINCOV_MC_SANITIZE)
  # AddressSanitizer + UndefinedBehaviorSanitizer; any finding aborts (docs/hardening.md).
  set(lincov_mc_sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  target_compile_options(lincov_mc_options INTERFACE
    $<BUILD_INTERFACE:${lincov_mc_sanitize_flags} -g>)
  target_link_options(lincov_mc_options INTERFACE $<BUILD_INTERFACE:${lincov_mc_sanitize_flags}>)
endif()
if(LINCOV_MC_FUZZ)
  # Coverage instrumentation for libFuzzer (clang only); the fuzz target links -fsanitize=fuzzer.
  target_compile_options(lincov_mc_options INTERFACE
    $<BUILD_INTERFACE:-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -g>)
  target_link_options(lincov_mc_options INTERFACE
    $<BUILD_INTERFACE:-fsanitize=address,undefined>)
endif()
if(LINCOV_MC_TSAN)
  target_compile_options(lincov_mc_options INTERFACE $<BUILD_INTERFACE:-fsanitize=thread -g>)
  # The Monte Carlo runner on std::thread instead of (uninstrumented) oneTBB: docs/montecarlo.md.
  target_compile_definitions(lincov_mc_options INTERFACE $<BUILD_INTERFACE:LINCOV_MC_STD_THREADS>)
  target_link_options(lincov_mc_options INTERFACE $<BUILD_INTERFACE:-fsanitize=thread>)
endif()

# lincov_mc_add_layer(NAME SOURCES... DEPS ...): one library per folder, linked only downward.
function(lincov_mc_add_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS" ${ARGN})
  # Only downward (cmake/LincovMcLayers.cmake).
  if(NOT DEFINED LINCOV_MC_LAYER_DEPS_${name})
    message(FATAL_ERROR "lincov_mc_add_layer(${name}): not a layer of cmake/LincovMcLayers.cmake")
  endif()
  foreach(dep IN LISTS L_DEPS)
    if(dep MATCHES "^lincov_mc::(.+)$" AND NOT CMAKE_MATCH_1 STREQUAL "options")
      if(NOT CMAKE_MATCH_1 IN_LIST LINCOV_MC_LAYER_DEPS_${name})
        message(FATAL_ERROR "layer '${name}' may not link ${dep}: it may link only "
                            "'${LINCOV_MC_LAYER_DEPS_${name}}' (cmake/LincovMcLayers.cmake)")
      endif()
    endif()
  endforeach()
  if(L_SOURCES)
    add_library(lincov_mc_${name} ${L_SOURCES})
    set(scope PUBLIC)
  else()
    add_library(lincov_mc_${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(lincov_mc::${name} ALIAS lincov_mc_${name})
  set_target_properties(lincov_mc_${name} PROPERTIES EXPORT_NAME ${name}
                                                 POSITION_INDEPENDENT_CODE ${LINCOV_MC_PIC})
  target_include_directories(lincov_mc_${name} ${scope}
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(lincov_mc_${name} ${scope} lincov_mc::options ${L_DEPS})
  install(TARGETS lincov_mc_${name} EXPORT lincov_mc_targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include)
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()
include(GNUInstallDirs)
install(TARGETS lincov_mc_options EXPORT lincov_mc_targets)
