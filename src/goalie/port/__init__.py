"""The robot port: the NAO's LoLA interface and cameras, and the simulated NAO behind them."""
