"""What every pushlearn node shares: the wire format of the project's messages, the node
plumbing and the plausibility bounds. Depends on no other pushlearn package."""
