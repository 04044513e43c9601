#include <gtest/gtest.h>

#include "relief/config.hpp"
#include "relief/error.hpp"

using namespace relief;

TEST(Config, EveryParameterRoundTripsThroughItsKey) {
  Config config;
  for (const ParameterInfo& p : parameter_table()) {
    EXPECT_EQ(get_parameter(config, p.key), p.default_value) << p.key;
    EXPECT_FALSE(p.description.empty()) << p.key;
    set_parameter(config, p.key, p.default_value);
  }
  EXPECT_NO_THROW(validate(config));
}

TEST(Config, ErrorsNameTheKey) {
  Config config;
  const auto message = [&](const char* key, const char* value) {
    try {
      set_parameter(config, key, value);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("ground.no_such_key", "1").find("ground.no_such_key"), std::string::npos);
  EXPECT_NE(message("map.resolution", "-0.1").find("map.resolution"), std::string::npos);
  EXPECT_NE(message("map.resolution", "abc").find("map.resolution"), std::string::npos);
  EXPECT_NE(message("ground.n_iter", "2.5").find("ground.n_iter"), std::string::npos);
  EXPECT_NE(message("backend", "cuda").find("backend"), std::string::npos);
  set_parameter(config, "ground.th_dist", "0.07");
  EXPECT_DOUBLE_EQ(config.ground.th_dist, 0.07);
}

TEST(Config, MapsTooLargeForTheCapAreRejectedBeforeAllocating) {
  Config config;
  config.map.length = 10000;
  config.map.resolution = 0.01;
  try {
    validate(config);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("map.length"), std::string::npos);
  }
}
