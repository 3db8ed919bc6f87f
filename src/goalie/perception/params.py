"""Vision parameters (config `vision.toml`). Pixels refer to the full-resolution image unless a
name says otherwise; HSV as OpenCV's (hue 0..180, saturation and value 0..255)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from goalie.config.ranges import between, ge, gt, range_field


@dataclass(frozen=True)
class FieldParams:
    """Field extraction (thesis §4.1.3)."""

    downsample: int
    """Work on an image this many times smaller per axis (3-4 in the thesis)."""
    hue_min: int
    hue_max: int
    saturation_min: int
    value_min: int
    column_gap_px: int
    """Non-green rows (at the reduced size) tolerated while scanning a column bottom-up."""
    median_columns: int
    """Running median over this many (reduced-size) columns of the scan before the hull."""
    min_green_fraction: float
    """Below this fraction of green pixels the frame has no field."""
    carpet_sample_fraction: float = range_field(between(0.05, 1.0))
    """The carpet's colour is learned from the green in this lower fraction of the image."""
    carpet_hue_spreads: float = range_field(ge(0.0))
    """Carpet: hue within this many robust spreads (1.4826 MAD) of the carpet's median hue."""
    carpet_hue_tolerance_min: float = range_field(ge(0.0))
    """... and at least this far (OpenCV hue units) from it is still carpet."""
    carpet_saturation_fraction: float = range_field(between(0.0, 1.0))
    """Carpet: saturation at least this fraction of the carpet's median saturation."""
    carpet_mode_separation: float = range_field(gt(0.0))
    """Two groups of hue in the carpet's sample this far apart (OpenCV hue units, medians) are
    two surfaces (the carpet and something white under a colour cast); the darker is taken."""
    carpet_mode_min_share: float = range_field(between(0.0, 0.5))
    """... when the smaller group holds at least this fraction of the sample."""
    fit_tolerance_px: float = range_field(gt(0.0))
    """A column top within this distance (full-resolution pixels) of a boundary line fits it."""
    second_line_min_columns: int = range_field(ge(1))
    """A second boundary line (a carpet corner) must explain this many more reduced columns."""


@dataclass(frozen=True)
class IpmParams:
    """Inverse-perspective image (thesis §4.2.7)."""

    m_per_px: float
    max_distance_m: float
    """Farthest ground distance mapped, metres."""
    min_distance_m: float
    margin_m: float
    """Border added around the seen ground, metres."""


@dataclass(frozen=True)
class CornerParams:
    """Corners by convexity defects on the binarized IPM image (thesis §4.1.1)."""

    white_value_min: int
    """Minimum of R, G, B for a line pixel."""
    white_saturation_max: int
    defect_depth_m: float
    """Convexity defects deeper than this are corner candidates."""
    extra_candidates: int
    """Up to this many Shi-Tomasi corners of the white mask are added as candidates (0: the
    thesis's convexity defects only)."""
    merge_radius_m: float
    """Junctions found closer than this are one."""
    candidate_merge_m: float
    """Candidates closer than this are tested once, at their mean."""
    square_half_m: float
    """Half side of the square traced around a candidate to count crossing lines."""
    square_min_valid: float
    """Fraction of the square that must lie in view; runs may not touch the unseen part."""
    nested_square_scales: tuple[float, ...]
    """Second pass (candidates the outer/inner square pair rejects): nested squares of these
    sizes (fractions of `square_half_m`); an arm counts when it crosses two of them in view.
    Empty: no second pass."""
    nested_min_valid: float
    """Fraction of each nested square that must lie in view."""
    arm_min_m: float
    """Each arm of a junction must be a line out to this distance where it is in view (the
    centre mark's 5 cm ticks are not arms)."""
    post_margin_m: float
    """Margin around the ground a detected goal post hides, marked unseen in the IPM image."""
    post_t_distance_m: float
    """An L with a goal post this close straight behind one of its arms is a T whose bar the
    post hides (0: off)."""
    ball_margin_m: float
    """Margin around the ground a detected ball hides, marked unseen in the IPM image."""
    min_run_m: float
    """A white run on the square shorter than this is noise."""
    max_run_m: float
    """A white run longer than this is not a line crossing."""
    angle_tolerance_rad: float
    """L and T arms must be this close to perpendicular / collinear."""
    x_angle_tolerance_rad: float
    """Opposite arms of an X must be this close to collinear (the centre circle bends them)."""
    sigma_m: float
    sigma_per_m: float
    """Position standard deviation: sigma_m + sigma_per_m * distance."""


@dataclass(frozen=True)
class PostParams:
    """Goal posts (thesis §4.1.2), checked against the camera pose's prediction."""

    colour: Literal["white", "yellow"]
    """"yellow" also requires the post's hue (the thesis's goals); "white" (SPL since 2015)
    takes any colour, since under a hall's light a white post is as often grey or tinted."""
    yellow_hue_min: int
    yellow_hue_max: int
    yellow_saturation_min: int
    max_distance_m: float
    sigma_m: float
    sigma_per_m: float
    column_gap_px: int = range_field(ge(0))
    """Non-carpet rows (reduced size) bridged while scanning for what stands on the carpet."""
    min_front_px: float = range_field(ge(0.0))
    """A candidate base lies at least this far (full-resolution pixels) below the boundary."""
    min_contrast: float = range_field(gt(0.0))
    """RGB distance between the bar and the ground one post width beside it, both sides."""
    min_contrast_fraction: float = range_field(between(0.0, 1.0))
    """Fraction of the checked heights where the bar must stand out on both sides."""
    max_colour_spread: float = range_field(gt(0.0))
    """Largest RGB distance of the bar's colour at a checked height from its median."""
    min_visible_height_m: float = range_field(ge(0.0))
    """The checked heights seen in the image must span this much of the post."""
    max_jersey_fraction: float = range_field(between(0.0, 1.0))
    """Above this fraction of jersey-coloured pixels beside it, a bar is a robot's limb."""
    jersey_saturation_over_bar: float = range_field(between(0.0, 255.0))
    """A jersey pixel is this much more saturated (HSV, 0-255) than the bar itself: under a
    warm hall light a white post, its net and the wall are all orange-tinted."""


@dataclass(frozen=True)
class BallParams:
    """The ball (thesis §5.2.1.1; black-and-white SPL ball or the thesis's orange ball)."""

    style: Literal["bw", "orange"]
    dark_value_max: int
    """Black patches of the ball: value below this."""
    dark_saturation_max: int
    orange_hue_min: int
    orange_hue_max: int
    orange_saturation_min: int
    radius_ratio_min: float
    radius_ratio_max: float
    """Measured / projected radius must lie in this range."""
    min_confidence: float
    """Classifier output needed to report a ball."""
    max_distance_m: float
    max_candidates: int
    sigma_m: float
    sigma_per_m: float
    cnn_min_confidence: float
    """`ball_detector = "cnn"`: network output p(ball) needed to report a ball."""
    cnn_max_candidates: int
    """`ball_detector = "cnn"`: pose-guided proposals given to the network per image."""
    cnn_max_candidates_lower: int
    """The same for the lower camera (a ball there is large and stands out: fewer)."""
    cnn_min_confidence_lower: float
    """p(ball) needed in the lower camera's image, which shows the keeper's own white feet."""
    max_balls: int
    """Balls reported per image (the MLP path: its best one only)."""


@dataclass(frozen=True)
class BallSearchParams:
    """The black-and-white ball where the camera pose is unknown (labelled real images):
    centre-surround proposals over scales (`ball_proposals`), checked by the patch verifier
    (`ball_verifier`)."""

    radii_px: tuple[float, ...]
    """Ball radii searched, pixels of a 640-pixel-wide image (scaled with the image width)."""
    min_contrast: float
    """Minimum core-minus-surround contrast of min(R, G, B), 0..255."""
    proposals_per_radius: int
    nms_fraction: float
    """Proposals of one radius closer than this fraction of it are one."""
    radius_factors: tuple[float, ...]
    """Each proposal is verified at its radius times these; the best scoring is kept."""
    min_confidence: float
    """Verifier output needed to report a ball."""
    max_balls: int
    cnn_min_confidence: float
    """`ball_detector = "cnn"`: network output p(ball) needed to report a ball."""
    cnn_proposals_per_radius: int
    """`ball_detector = "cnn"`: proposals per radius given to the network."""


@dataclass(frozen=True)
class VisionParams:
    field: FieldParams
    ipm: IpmParams
    corners: CornerParams
    posts: PostParams
    ball: BallParams
    ball_search: BallSearchParams
    ball_detector: Literal["cnn", "mlp"]
    """"cnn": the learned patch network (`ball_cnn`, proposals from the camera pose, both
    cameras, every ball); "mlp": the hand-made candidates and the numpy patch classifier and
    verifier (upper camera, the best ball). The orange ball has the MLP only."""
    lower_camera: bool
    """Look for the ball in the lower camera's image too (`ball_detector = "cnn"` only)."""
