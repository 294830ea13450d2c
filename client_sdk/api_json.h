#pragma once
// JSON encoding of the API types (server side) and strict decoding (client side). Decoding never
// throws: garbage, truncated bodies and wrong types come back as an Error naming the field.
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "client_sdk/api_types.h"

namespace skygvins::api {

void to_json(nlohmann::json& j, const HealthComponent& v);
void to_json(nlohmann::json& j, const RobotHealth& v);
void to_json(nlohmann::json& j, const ServiceHealth& v);
void to_json(nlohmann::json& j, const Pose& v);
void to_json(nlohmann::json& j, const Satellite& v);
void to_json(nlohmann::json& j, const SatelliteList& v);
void to_json(nlohmann::json& j, const RobotSummary& v);
void to_json(nlohmann::json& j, const TruthPoint& v);

std::string ToJson(const Pose& v);
std::string ToJson(const SatelliteList& v);
std::string ToJson(const RobotHealth& v);
std::string ToJson(const ServiceHealth& v);
std::string ToJson(const GroundTruth& v);
std::string ToJson(const std::vector<RobotSummary>& v);  // {"robots": [...]}
// {"error": {"code": code, "message": message}}
std::string ErrorJson(const std::string& code, const std::string& message);

Result<Pose> ParsePose(std::string_view body);
Result<SatelliteList> ParseSatellites(std::string_view body);
Result<RobotHealth> ParseRobotHealth(std::string_view body);
Result<ServiceHealth> ParseServiceHealth(std::string_view body);
Result<GroundTruth> ParseGroundTruth(std::string_view body);
Result<std::vector<RobotSummary>> ParseRobots(std::string_view body);
// Parses {"error": {...}} into *code/*message; false if the body is not an API error.
bool ParseErrorBody(std::string_view body, std::string* code, std::string* message);
// One SSE event (event name + data line payload).
Result<StreamEvent> ParseStreamEvent(const std::string& event, std::string_view data);

}  // namespace skygvins::api
