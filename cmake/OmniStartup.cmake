# Start-up cost of the executables that use the project's shared libraries.
#
# The dynamic loader resolves each symbol by walking the process's libraries in load order:
# the executable's own DT_NEEDED list first, then each library's in turn. Most of the symbols
# resolved at start-up are Fast DDS's own and those of the libraries it uses (libstdc++,
# Fast CDR, foonathan_memory, tinyxml2, OpenSSL). With the project's seven shared libraries
# at the head of the executable's list, every one of those lookups walks past them first.
# omni_startup_link_order(TARGET) names those outside libraries first, so their lookups end
# early. It changes no symbol binding (no library interposes another's symbols) and is a
# no-op for static builds.
function(omni_startup_link_order target)
  if(NOT OMNI_SHARED_LIBS OR NOT TARGET fastrtps)
    return()
  endif()
  # --no-as-needed: kept in DT_NEEDED, in this order, although the executable's own objects
  # may not reference them directly.
  target_link_options(${target} PRIVATE
    "SHELL:-Wl,--push-state,--no-as-needed $<TARGET_LINKER_FILE:fastrtps> $<TARGET_LINKER_FILE:fastcdr> -lstdc++ -lm -lgcc_s -lc $<TARGET_LINKER_FILE:foonathan_memory> $<TARGET_LINKER_FILE:tinyxml2::tinyxml2> $<TARGET_LINKER_FILE:OpenSSL::Crypto> $<TARGET_LINKER_FILE:OpenSSL::SSL> -Wl,--pop-state")
endfunction()
