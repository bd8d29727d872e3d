add_library(soadyn_io
  chain_file.cpp
  csv.cpp
  json.cpp
  model_file.cpp
  npy.cpp
  urdf.cpp)
add_library(soadyn::io ALIAS soadyn_io)
target_link_libraries(soadyn_io PUBLIC soadyn::core PRIVATE tinyxml2::tinyxml2 soadyn_warnings)
