# hxdem_proto: C++ generated from every .proto under proto/ (messages and gRPC
# stubs). Outputs mirror the source tree under the build dir, so callers write
# #include "hxdem/v1/case.pb.h" or "google/rpc/error_details.pb.h".
#
# Written with add_custom_command rather than protobuf_generate() because the
# Debian 12 gRPC package ships no protobuf_generate helper for the gRPC plugin,
# and one explicit command is easier to read than two macro layers.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

if(TARGET gRPC::grpc_cpp_plugin)
  set(HXDEM_GRPC_CPP_PLUGIN $<TARGET_FILE:gRPC::grpc_cpp_plugin>)
else()
  find_program(HXDEM_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
endif()

set(HXDEM_PROTO_SRC_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(HXDEM_PROTO_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})

# CONFIGURE_DEPENDS: a new .proto file is picked up by the next build without
# re-running cmake by hand.
file(GLOB HXDEM_PROTO_FILES CONFIGURE_DEPENDS
     RELATIVE ${HXDEM_PROTO_SRC_DIR}
     ${HXDEM_PROTO_SRC_DIR}/hxdem/v1/*.proto
     ${HXDEM_PROTO_SRC_DIR}/google/rpc/*.proto)

set(HXDEM_PROTO_ABS_FILES)
set(HXDEM_PROTO_GENERATED)
foreach(rel ${HXDEM_PROTO_FILES})
  string(REGEX REPLACE "\\.proto$" "" stem ${rel})
  list(APPEND HXDEM_PROTO_ABS_FILES ${HXDEM_PROTO_SRC_DIR}/${rel})
  list(APPEND HXDEM_PROTO_GENERATED
       ${HXDEM_PROTO_OUT_DIR}/${stem}.pb.cc
       ${HXDEM_PROTO_OUT_DIR}/${stem}.pb.h
       ${HXDEM_PROTO_OUT_DIR}/${stem}.grpc.pb.cc
       ${HXDEM_PROTO_OUT_DIR}/${stem}.grpc.pb.h)
endforeach()

string(REPLACE ";" " " HXDEM_PROTO_FILES_TEXT "${HXDEM_PROTO_FILES}")
# google/protobuf/any.proto etc. come from protobuf's own include dir(s).
set(HXDEM_PROTO_IMPORT_ARGS)
foreach(dir ${Protobuf_INCLUDE_DIRS})
  list(APPEND HXDEM_PROTO_IMPORT_ARGS --proto_path=${dir})
endforeach()

# One protoc run for all files: a file's output depends on the files it
# imports, so regenerating everything when any .proto changes is both correct
# and cheap (well under a second).
add_custom_command(
  OUTPUT ${HXDEM_PROTO_GENERATED}
  COMMAND protobuf::protoc
          --proto_path=${HXDEM_PROTO_SRC_DIR}
          ${HXDEM_PROTO_IMPORT_ARGS}
          --cpp_out=${HXDEM_PROTO_OUT_DIR}
          --grpc_out=${HXDEM_PROTO_OUT_DIR}
          --plugin=protoc-gen-grpc=${HXDEM_GRPC_CPP_PLUGIN}
          ${HXDEM_PROTO_FILES}
  WORKING_DIRECTORY ${HXDEM_PROTO_SRC_DIR}
  DEPENDS ${HXDEM_PROTO_ABS_FILES} protobuf::protoc
  COMMENT "Generating C++ and gRPC code from ${HXDEM_PROTO_FILES_TEXT}"
  VERBATIM)

add_library(hxdem_proto STATIC ${HXDEM_PROTO_GENERATED})
target_include_directories(hxdem_proto PUBLIC ${HXDEM_PROTO_OUT_DIR} ${Protobuf_INCLUDE_DIRS})
target_link_libraries(hxdem_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
set_target_properties(hxdem_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The case library: parse, validate, hash case files. Depends on hxdem_proto
# only (never the engine) so the client can validate cases offline.
add_subdirectory(case)
