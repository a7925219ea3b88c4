"""The problem statement and its transcription."""
