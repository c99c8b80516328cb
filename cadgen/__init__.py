"""cadgen"""
