// Joint types as a GoogleTest parameter, named after the type:
//   INSTANTIATE_TEST_SUITE_P(AllJointTypes, Suite, ::testing::ValuesIn(all_joint_types()),
//                            joint_type_param_name);
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "core/joint_traits.hpp"

namespace soadyn::test {

// "revolute", "prismatic", …: the test's name suffix.
inline std::string joint_type_param_name(const ::testing::TestParamInfo<JointType>& info) {
  return std::string(joint_type_name(info.param));
}

}  // namespace soadyn::test
