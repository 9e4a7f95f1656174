#pragma once
// A 5×7 pixel font for the racing film's captions (torcs/film.hpp): digits, capital letters (small ones are drawn
// as capitals) and the punctuation of numbers and units. Each glyph is 7 rows of 5 pixels, '#' lit, read row by
// row; a character without a glyph is drawn as '?'.

#include "torcs/picture.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstddef>
#include <string_view>

namespace mapg::torcs {

namespace detail {

struct Glyph {
  char c;
  std::string_view rows;  // 35 characters: 7 rows of 5
};

inline constexpr std::array<Glyph, 49> glyphs{{
    {' ', "....." "....." "....." "....." "....." "....." "....."},
    {'0', ".###." "#...#" "#..##" "#.#.#" "##..#" "#...#" ".###."},
    {'1', "..#.." ".##.." "..#.." "..#.." "..#.." "..#.." ".###."},
    {'2', ".###." "#...#" "....#" "...#." "..#.." ".#..." "#####"},
    {'3', "#####" "...#." "..#.." "...#." "....#" "#...#" ".###."},
    {'4', "...#." "..##." ".#.#." "#..#." "#####" "...#." "...#."},
    {'5', "#####" "#...." "####." "....#" "....#" "#...#" ".###."},
    {'6', "..##." ".#..." "#...." "####." "#...#" "#...#" ".###."},
    {'7', "#####" "....#" "...#." "..#.." ".#..." ".#..." ".#..."},
    {'8', ".###." "#...#" "#...#" ".###." "#...#" "#...#" ".###."},
    {'9', ".###." "#...#" "#...#" ".####" "....#" "...#." ".##.."},
    {'A', ".###." "#...#" "#...#" "#####" "#...#" "#...#" "#...#"},
    {'B', "####." "#...#" "#...#" "####." "#...#" "#...#" "####."},
    {'C', ".###." "#...#" "#...." "#...." "#...." "#...#" ".###."},
    {'D', "####." "#...#" "#...#" "#...#" "#...#" "#...#" "####."},
    {'E', "#####" "#...." "#...." "####." "#...." "#...." "#####"},
    {'F', "#####" "#...." "#...." "####." "#...." "#...." "#...."},
    {'G', ".###." "#...#" "#...." "#.###" "#...#" "#...#" ".####"},
    {'H', "#...#" "#...#" "#...#" "#####" "#...#" "#...#" "#...#"},
    {'I', ".###." "..#.." "..#.." "..#.." "..#.." "..#.." ".###."},
    {'J', "..###" "...#." "...#." "...#." "...#." "#..#." ".##.."},
    {'K', "#...#" "#..#." "#.#.." "##..." "#.#.." "#..#." "#...#"},
    {'L', "#...." "#...." "#...." "#...." "#...." "#...." "#####"},
    {'M', "#...#" "##.##" "#.#.#" "#.#.#" "#...#" "#...#" "#...#"},
    {'N', "#...#" "#...#" "##..#" "#.#.#" "#..##" "#...#" "#...#"},
    {'O', ".###." "#...#" "#...#" "#...#" "#...#" "#...#" ".###."},
    {'P', "####." "#...#" "#...#" "####." "#...." "#...." "#...."},
    {'Q', ".###." "#...#" "#...#" "#...#" "#.#.#" "#..#." ".##.#"},
    {'R', "####." "#...#" "#...#" "####." "#.#.." "#..#." "#...#"},
    {'S', ".####" "#...." "#...." ".###." "....#" "....#" "####."},
    {'T', "#####" "..#.." "..#.." "..#.." "..#.." "..#.." "..#.."},
    {'U', "#...#" "#...#" "#...#" "#...#" "#...#" "#...#" ".###."},
    {'V', "#...#" "#...#" "#...#" "#...#" "#...#" ".#.#." "..#.."},
    {'W', "#...#" "#...#" "#...#" "#.#.#" "#.#.#" "#.#.#" ".#.#."},
    {'X', "#...#" "#...#" ".#.#." "..#.." ".#.#." "#...#" "#...#"},
    {'Y', "#...#" "#...#" ".#.#." "..#.." "..#.." "..#.." "..#.."},
    {'Z', "#####" "....#" "...#." "..#.." ".#..." "#...." "#####"},
    {'.', "....." "....." "....." "....." "....." ".##.." ".##.."},
    {',', "....." "....." "....." "....." ".##.." "..#.." ".#..."},
    {'-', "....." "....." "....." "#####" "....." "....." "....."},
    {'+', "....." "..#.." "..#.." "#####" "..#.." "..#.." "....."},
    {'=', "....." "....." "#####" "....." "#####" "....." "....."},
    {':', "....." ".##.." ".##.." "....." ".##.." ".##.." "....."},
    {'/', "....." "....#" "...#." "..#.." ".#..." "#...." "....."},
    {'(', "...#." "..#.." ".#..." ".#..." ".#..." "..#.." "...#."},
    {')', ".#..." "..#.." "...#." "...#." "...#." "..#.." ".#..."},
    {'%', "##..." "##..#" "...#." "..#.." ".#..." "#..##" "...##"},
    {'#', ".#.#." "#####" ".#.#." ".#.#." ".#.#." "#####" ".#.#."},
    {'?', ".###." "#...#" "....#" "...#." "..#.." "....." "..#.."},
}};

inline std::string_view glyph_of(char c) {
  const char upper = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const auto* g = std::find_if(glyphs.begin(), glyphs.end(), [upper](const Glyph& glyph) { return glyph.c == upper; });
  return g != glyphs.end() ? g->rows : glyphs.back().rows;
}

}  // namespace detail

/// Pixels per character of `draw_text` at `size` (each font pixel a size × size square): 6 across (a column of
/// space between letters) and 8 down (a row between lines).
inline constexpr int text_advance(int size) { return 6 * size; }
inline constexpr int text_line_height(int size) { return 8 * size; }

/// Draws `text` (lines split at '\n') into `raster` with its top left corner at pixel (x, y), in `colour`;
/// what falls outside the raster is cut off.
inline void draw_text(Raster& raster, int x, int y, std::string_view text, int size, detail::Rgb colour) {
  int column = x;
  for (const char c : text) {
    if (c == '\n') {
      column = x;
      y += text_line_height(size);
      continue;
    }
    const std::string_view rows = detail::glyph_of(c);
    for (int gy = 0; gy < 7; ++gy) {
      for (int gx = 0; gx < 5; ++gx) {
        if (rows[static_cast<std::size_t>(gy * 5 + gx)] != '#') continue;
        for (int py = y + gy * size; py < y + (gy + 1) * size; ++py) {
          for (int px = column + gx * size; px < column + (gx + 1) * size; ++px) {
            if (px < 0 || py < 0 || px >= raster.width || py >= raster.height) continue;
            const std::size_t k = (static_cast<std::size_t>(py) * raster.width + px) * 3;
            raster.rgb[k] = colour.r;
            raster.rgb[k + 1] = colour.g;
            raster.rgb[k + 2] = colour.b;
          }
        }
      }
    }
    column += text_advance(size);
  }
}

}  // namespace mapg::torcs
