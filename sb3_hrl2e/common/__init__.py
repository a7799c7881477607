"""Pieces shared by HRL2E, HIRO and HAC: vectorized ensemble layers, buffers, goal functions."""
