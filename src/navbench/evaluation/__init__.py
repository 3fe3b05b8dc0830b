"""The one episode loop, the methods it runs, the records it writes and the runners."""
