// Small text helpers shared by validation and the registry: naming rules and "did you mean".
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace dde::text {

bool isUpperCamel(std::string_view name);  // Counter, PassThrough
bool isUpperSnake(std::string_view name);  // OUT, FACE_TRACK
bool isSnakeCase(std::string_view name);   // delay_ms, source2

std::size_t editDistance(std::string_view a, std::string_view b);

// The candidate closest to WORD when it is close enough to be a likely typo, else "".
std::string closest(std::string_view word, const std::vector<std::string>& candidates);

// " (did you mean 'X'?)" or "".
std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates);

std::string join(const std::vector<std::string>& items, std::string_view separator);

// TEXT as a JSON string literal, quotes included (control characters other than \n become spaces).
std::string jsonString(std::string_view text);

}  // namespace dde::text
