add_executable(soadyn soadyn.cpp cli.cpp cmd_bench.cpp cmd_eval.cpp cmd_info.cpp cmd_rollout.cpp)
target_link_libraries(soadyn PRIVATE soadyn::core soadyn::io soadyn::parallel soadyn_warnings)
