# sddt::core: the INN, base and learned systems, the policy, model files, rollouts, Floquet.
# What a robot controller links: Eigen, Boost.Odeint (header-only) and nlohmann-json only.
sddt_add_library(core SOURCES
  atomic_file.cpp base_system.cpp floquet.cpp inn.cpp model_io.cpp model_report.cpp
  pass_workers.cpp policy.cpp rollout.cpp)
target_link_libraries(sddt_core
  PUBLIC Eigen3::Eigen
  PRIVATE Boost::boost nlohmann_json::nlohmann_json)

# The INN's batched kernels, one source compiled for three instruction sets (inn_kernels.hpp);
# CouplingInn picks one at run time, so the library still runs on any x86-64.
set(SDDT_KERNEL_ISAS baseline avx2 avx512)
set(SDDT_KERNEL_FLAGS_baseline "")
set(SDDT_KERNEL_BYTES_baseline 16)
set(SDDT_KERNEL_FLAGS_avx2 -mavx2 -mfma)
set(SDDT_KERNEL_BYTES_avx2 32)
set(SDDT_KERNEL_FLAGS_avx512 -mavx512f -mavx512dq -mavx512vl -mavx512bw -mavx2 -mfma
    -mprefer-vector-width=512)
set(SDDT_KERNEL_BYTES_avx512 64)
foreach(isa IN LISTS SDDT_KERNEL_ISAS)
  add_library(sddt_core_kernels_${isa} OBJECT inn_kernels.cpp)
  set_target_properties(sddt_core_kernels_${isa} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_definitions(sddt_core_kernels_${isa} PRIVATE
    SDDT_KERNEL_NS=${isa} SDDT_KERNEL_NAME="${isa}" SDDT_VECTOR_BYTES=${SDDT_KERNEL_BYTES_${isa}})
  # Contracted multiply-adds where the instruction set has them; same results run to run.
  target_compile_options(sddt_core_kernels_${isa} PRIVATE ${SDDT_WARNINGS}
    ${SDDT_KERNEL_FLAGS_${isa}} -ffp-contract=fast -fno-math-errno)
  target_sources(sddt_core PRIVATE $<TARGET_OBJECTS:sddt_core_kernels_${isa}>)
endforeach()
