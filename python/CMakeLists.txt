# The Python package hxdem (python/hxdem: load, Client, report, compare) and
# its gRPC stubs, generated at build time into <build>/python/hxdem/v1 so that
# they always match proto/. The package joins the two directories
# (pkgutil.extend_path in hxdem/__init__.py); PYTHONPATH needs both.
#
# The interpreter: Debian's /usr/bin/python3 first, since the Debian packages
# the report needs (python3-numpy, python3-h5py, python3-matplotlib,
# python3-grpcio, python3-protobuf) install into its dist-packages; another
# python3 earlier on PATH (pyenv, a venv) usually lacks them.
find_program(HXDEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HXDEM_PYTHON)
  find_program(HXDEM_PYTHON NAMES python3)
endif()
set(HXDEM_PYTHON_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")
set(HXDEM_PYTHON_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "")

# Stubs: protoc's own --python_out (the protoc of the C++ build, whose
# generated code matches Debian's python3-protobuf 3.21 runtime) and the
# grpc_python_plugin of protobuf-compiler-grpc (already a build dependency).
# Debian's python3-grpc-tools 1.14 bundles a protoc too old for that runtime.
find_package(Protobuf)  # protobuf::protoc is scoped to the directory that found it
set(hxdem_proto_dir ${PROJECT_SOURCE_DIR}/proto)
find_program(HXDEM_GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(HXDEM_GRPC_PYTHON_PLUGIN AND TARGET protobuf::protoc)
  set(stubs)
  foreach(stem case service)
    list(APPEND stubs ${CMAKE_CURRENT_BINARY_DIR}/hxdem/v1/${stem}_pb2.py
                      ${CMAKE_CURRENT_BINARY_DIR}/hxdem/v1/${stem}_pb2_grpc.py)
  endforeach()
  add_custom_command(
    OUTPUT ${stubs}
    COMMAND protobuf::protoc --proto_path=${hxdem_proto_dir}
            --python_out=${CMAKE_CURRENT_BINARY_DIR}
            --grpc_python_out=${CMAKE_CURRENT_BINARY_DIR}
            --plugin=protoc-gen-grpc_python=${HXDEM_GRPC_PYTHON_PLUGIN}
            hxdem/v1/case.proto hxdem/v1/service.proto
    WORKING_DIRECTORY ${hxdem_proto_dir}
    DEPENDS ${hxdem_proto_dir}/hxdem/v1/case.proto ${hxdem_proto_dir}/hxdem/v1/service.proto
            protobuf::protoc
    COMMENT "Generating the Python gRPC stubs of hxdem/v1"
    VERBATIM)
  add_custom_target(hxdem_python_stubs ALL DEPENDS ${stubs})
else()
  message(STATUS "grpc_python_plugin not found: no Python stubs (hxdem.Client); install protobuf-compiler-grpc")
endif()
