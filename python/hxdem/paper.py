"""The paper's published numbers, for the paper case's summary table.

Source: Guo et al., DEM study on flow characteristics of granular material in a
heat exchanger with immersed tubes, as tabulated in REPRODUCTION.md ("What the
paper reports"). Velocities are the downward speed in m/s, voidages fractions.
"""

# Mean downward velocity of each flow region [m/s].
REGION_DOWNWARD_SPEED = {"MFRC": 6.5e-4, "MFRL": 6.3e-4, "MFRR": 6.3e-4, "FAR": 5.6e-4, "BL": 5.6e-4}

# Ratio of the flow areas MFRC : MFRL [-].
AREA_RATIO_MFRC_MFRL = 0.97

# Time-averaged voidage of the areas of Fig. 8 [-], by the names the engine gives them.
VOIDAGE = {"below lower tubes": 0.594, "beside lower tubes": 0.536, "major flow regions": 0.436}


def voidage_of(area_name):
    """The paper's voidage of an area, or None. The engine may qualify a name
    with the paper's area numbers ("below lower tubes (areas 3-4)" in the
    paper case), so the part before " (" is what is looked up."""
    return VOIDAGE.get(area_name.split(" (")[0].strip())

# Dimensionless residence time across the width: the smallest (between the two
# tube columns) and the largest (beside the tubes, position No. 5), "about".
RT_MIN = 0.95
RT_MAX = 1.11
