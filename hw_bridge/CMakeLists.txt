# hw_bridge: the hardware bridge (issue 8) lands here.
