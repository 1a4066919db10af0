"""The reproduction report (make reproduce): inputs, the claims and their rules, REPORT.md."""
