# Contracts: DDS IDL (types generated at build time with fastddsgen, never committed), the QoS
# XML profile (embedded into the binaries, overridable by a file), and the JSON API (openapi.yaml).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(SKYGVINS_IDL_NAMES dds_common dds_imu dds_image dds_features dds_gnss dds_truth)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(gen_sources "")
set(idl_files "")
foreach(n ${SKYGVINS_IDL_NAMES})
  list(APPEND idl_files ${CMAKE_CURRENT_SOURCE_DIR}/idl/${n}.idl)
  list(APPEND gen_sources ${gen_dir}/${n}.cxx ${gen_dir}/${n}PubSubTypes.cxx)
endforeach()
add_custom_command(
  OUTPUT ${gen_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${FASTDDSGEN} -replace -d ${gen_dir} -I ${CMAKE_CURRENT_SOURCE_DIR}/idl ${idl_files} > ${gen_dir}/fastddsgen.log
  DEPENDS ${idl_files}
  COMMENT "fastddsgen: generating Sky-GVINS DDS types"
  VERBATIM)

# Generated code: not ours, so no warnings-as-errors; included as SYSTEM headers.
add_library(skygvins_proto_dds STATIC ${gen_sources})
add_library(skygvins::proto_dds ALIAS skygvins_proto_dds)
target_include_directories(skygvins_proto_dds SYSTEM PUBLIC ${gen_dir})
target_link_libraries(skygvins_proto_dds PUBLIC fastcdr fastrtps)
target_compile_options(skygvins_proto_dds PRIVATE -w)

# The QoS profile, embedded as a string so binaries work from any directory.
set(qos_xml ${CMAKE_CURRENT_SOURCE_DIR}/qos/skygvins_qos.xml)
set(qos_cc ${CMAKE_CURRENT_BINARY_DIR}/qos_profile_embedded.cc)
add_custom_command(
  OUTPUT ${qos_cc}
  COMMAND ${CMAKE_COMMAND} -DIN=${qos_xml} -DOUT=${qos_cc} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_qos.cmake
  DEPENDS ${qos_xml} ${CMAKE_CURRENT_SOURCE_DIR}/embed_qos.cmake
  VERBATIM)

# Participant/topic helpers shared by the server (readers) and `skygvins replay` (writers).
skygvins_add_library(dds SOURCES dds_bus.cc ubx_signals.cc ${qos_cc} PUBLIC_DEPS skygvins::proto_dds skygvins::common)
