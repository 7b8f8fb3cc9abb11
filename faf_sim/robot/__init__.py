"""The HSR-like robot: MJCF names, limits and keyframes (constants), and index views (state)."""
