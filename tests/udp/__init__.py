"""Real-UDP tests: the SITL and the companion as separate processes over loopback."""
