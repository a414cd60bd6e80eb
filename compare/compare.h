#pragma once
/// compare: not written yet. It will hold
///   CompareResult compare(const Image& reference, const Image& test, const CompareConfig&);
/// generic metrics (mean/max absolute error with its pixel and channel, RMSE, PSNR, percentiles,
/// pixels over the warn and fail thresholds), difference maps, and the technique-aware
/// classification of failing pixels (nonfinite, edge, mirror_leak, reflection_mismatch,
/// double_blend, shadow_overhang, false_shadow, missing_shadow, other) that decides the verdict.
/// It knows images and the AOV contract of core/aov.h, never the renderers.
