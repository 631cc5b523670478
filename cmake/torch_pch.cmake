# Parsing LibTorch's headers is most of the time it takes to compile a file that uses them
# (about 30 of 50 s). The files that include them, directly or through ftquad's own headers,
# share one precompiled <torch/torch.h>; every other file skips it, since loading the
# precompiled header (570 MB) costs about 12 s. The object code is the same either way.
# Which files use LibTorch is read from their #include lines when CMake configures: a file
# that starts or stops using it after that only compiles more slowly until the next
# configure, never wrongly.

# Sets OUT to ON when FILE includes a LibTorch header, itself or through "ftquad/..." headers.
function(ftquad_uses_torch file out)
  get_property(known GLOBAL PROPERTY "ftquad_uses_torch:${file}" SET)
  if(NOT known)
    set_property(GLOBAL PROPERTY "ftquad_uses_torch:${file}" OFF)  # ends include cycles
    file(STRINGS "${file}" includes REGEX "^#include [<\"](torch|ATen|c10|ftquad)/")
    set(uses OFF)
    foreach(line IN LISTS includes)
      if(line MATCHES "^#include <(torch|ATen|c10)/")
        set(uses ON)
      elseif(line MATCHES "^#include \"(ftquad/[^\"]+)\"")
        ftquad_uses_torch("${PROJECT_SOURCE_DIR}/src/${CMAKE_MATCH_1}" header_uses)
        if(header_uses)
          set(uses ON)
        endif()
      endif()
      if(uses)
        break()
      endif()
    endforeach()
    set_property(GLOBAL PROPERTY "ftquad_uses_torch:${file}" ${uses})
  endif()
  get_property(uses GLOBAL PROPERTY "ftquad_uses_torch:${file}")
  set(${out} ${uses} PARENT_SCOPE)
endfunction()

# Gives the LibTorch files of each target the first target's precompiled <torch/torch.h>.
function(ftquad_precompile_torch)
  set(owner "")
  foreach(target IN LISTS ARGN)
    get_target_property(sources ${target} SOURCES)
    foreach(source IN LISTS sources)
      get_filename_component(path "${source}" ABSOLUTE BASE_DIR "${PROJECT_SOURCE_DIR}")
      ftquad_uses_torch("${path}" uses)
      if(NOT uses)
        set_source_files_properties(${source} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
      endif()
    endforeach()
    if(owner)
      target_precompile_headers(${target} REUSE_FROM ${owner})
    else()
      target_precompile_headers(${target} PRIVATE <torch/torch.h>)
      set(owner ${target})
    endif()
  endforeach()
endfunction()

# The layers below LibTorch stay below it: configuring fails when a file of these targets
# includes a LibTorch header (itself or through ftquad's headers).
function(ftquad_check_no_torch)
  foreach(target IN LISTS ARGN)
    get_target_property(sources ${target} SOURCES)
    foreach(source IN LISTS sources)
      get_filename_component(path "${source}" ABSOLUTE BASE_DIR "${PROJECT_SOURCE_DIR}")
      ftquad_uses_torch("${path}" uses)
      if(uses)
        message(FATAL_ERROR "${source} (target ${target}) includes LibTorch, which ${target} must not use")
      endif()
    endforeach()
  endforeach()
endfunction()
