"""Logs of the keeper's runs (MCAP, JSON messages with a JSON schema per channel) and their
replay."""
