"""MJCF assets of faf-sim: the HSR-like robot (hsr/) and household props (props/)."""
