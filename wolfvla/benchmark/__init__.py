"""The WOLF-VLA benchmark: metrics, references, policies, protocol, results."""
