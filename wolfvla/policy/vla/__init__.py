"""The VLA policy: a frozen camera encoder, instruction and state in, action chunks out."""
