#pragma once
/// The lecture's depth-stencil vocabulary (XNA 4 `DepthStencilState`) and the one place it is
/// applied to GL. A pixel passes the stencil test when
///     (ReferenceStencil & StencilMask) StencilFunction (stencil value & StencilMask)
/// (the reference is the left-hand side). Then StencilFail, StencilDepthBufferFail or StencilPass
/// updates the value, only in the bits of StencilWriteMask. XNA's Increment/Decrement WRAP
/// (GL_INCR_WRAP/GL_DECR_WRAP), the *Saturation forms clamp (GL_INCR/GL_DECR): GL names them
/// the other way round.

#include <array>
#include <cstdint>
#include <vector>

namespace stencilref::raster {

enum class CompareFunction {
    Always,
    Never,
    Equal,
    NotEqual,
    Less,
    LessEqual,
    Greater,
    GreaterEqual
};
enum class StencilOperation {
    Keep,
    Zero,
    Replace,              ///< with ReferenceStencil
    Increment,            ///< wraps 255 -> 0 (GL_INCR_WRAP)
    IncrementSaturation,  ///< clamps at 255 (GL_INCR)
    Decrement,            ///< wraps 0 -> 255 (GL_DECR_WRAP)
    DecrementSaturation,  ///< clamps at 0 (GL_DECR)
    Invert                ///< bitwise not
};

inline constexpr std::array<CompareFunction, 8> kAllCompareFunctions = {
    CompareFunction::Always,   CompareFunction::Never,       CompareFunction::Equal,
    CompareFunction::NotEqual, CompareFunction::Less,        CompareFunction::LessEqual,
    CompareFunction::Greater,  CompareFunction::GreaterEqual};
inline constexpr std::array<StencilOperation, 8> kAllStencilOperations = {
    StencilOperation::Keep,
    StencilOperation::Zero,
    StencilOperation::Replace,
    StencilOperation::Increment,
    StencilOperation::IncrementSaturation,
    StencilOperation::Decrement,
    StencilOperation::DecrementSaturation,
    StencilOperation::Invert};

/// XNA 4's DepthStencilState, with its defaults (depth test LessEqual on, stencil off).
struct DepthStencilState {
    bool DepthBufferEnable = true;
    bool DepthBufferWriteEnable = true;
    CompareFunction DepthBufferFunction = CompareFunction::LessEqual;

    bool StencilEnable = false;
    CompareFunction StencilFunction = CompareFunction::Always;
    int ReferenceStencil = 0;
    std::uint8_t StencilMask = 0xFF;
    std::uint8_t StencilWriteMask = 0xFF;
    StencilOperation StencilPass = StencilOperation::Keep;
    StencilOperation StencilFail = StencilOperation::Keep;
    StencilOperation StencilDepthBufferFail = StencilOperation::Keep;
};

const char* compareFunctionName(CompareFunction f);
const char* stencilOperationName(StencilOperation op);

namespace detail {

/// Applies `state` to the current GL context: the one place the depth and stencil state is set.
void applyDepthStencilState(const DepthStencilState& state);

/// What clearTargets clears: colour attachment 0 to `colour`, attachment i + 1 to channels[i],
/// depth and stencil.
struct ClearValues {
    float colour[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    float depth = 1.0f;
    int stencil = 0;
    std::vector<float> channels;  ///< clear values of the R32F attachments 1, 2, ...
};

/// Clears the bound framebuffer's colour, depth and stencil. glClear obeys the write masks (and
/// the scissor test) but ignores the stencil and depth tests, so this first resets every write
/// mask (colour of all draw buffers, depth, stencil) to "write everything" and disables the
/// scissor test; `scissor`, when given (x, y, w, h in GL pixels), limits the clear.
void clearTargets(const ClearValues& values, const int* scissor = nullptr);

}  // namespace detail
}  // namespace stencilref::raster
